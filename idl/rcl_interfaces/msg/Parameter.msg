# A named parameter value.
string name
ParameterValue value
