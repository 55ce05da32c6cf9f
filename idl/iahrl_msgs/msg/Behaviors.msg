# One behaviour per high-level action, in action order (the field is not named after the
# type: IDL identifiers are case-insensitive). Plain.
uint32 CAPACITY=4
StepStamp stamp
uint64 count
Behavior[4] items          # items[i] realises action i
