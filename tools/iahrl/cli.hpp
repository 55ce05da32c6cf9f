#pragma once
// The `iahrl` command line: one function per verb.

#include <string>
#include <vector>

namespace iahrl::cli {

int launch(const std::string& file, const std::vector<std::string>& sets);
int node_list(double wait_s);
int topic_list(double wait_s, bool types);
int topic_echo(const std::string& topic, int count, double timeout_s, bool full);
int topic_hz(const std::string& topic, double duration_s, double timeout_s);

}  // namespace iahrl::cli
