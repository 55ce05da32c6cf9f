# Parameter names, and the prefixes (dotted namespaces) they fall under.
string[] names
string[] prefixes
