# Published on /parameter_events when a node declares, changes or deletes parameters.
builtin_interfaces/Time stamp
string node
Parameter[] new_parameters
Parameter[] changed_parameters
Parameter[] deleted_parameters
