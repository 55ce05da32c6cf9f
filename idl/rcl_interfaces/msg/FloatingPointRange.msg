# The range a double parameter may take (step 0: any value in [from_value, to_value]).
float64 from_value
float64 to_value
float64 step
