# The outcome of setting one parameter (or a set, atomically); `reason` says why it failed.
bool successful
string reason
