# The current time of a simulated clock (published on /clock).
builtin_interfaces/Time clock
