# The range an integer parameter may take (step 0: any value in [from_value, to_value]).
int64 from_value
int64 to_value
uint64 step
