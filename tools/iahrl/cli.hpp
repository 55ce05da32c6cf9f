#pragma once
// The `iahrl` command line: one function per verb.

#include <cstdint>
#include <string>
#include <vector>

#include "iahrl/graph/bringup.hpp"

namespace iahrl::cli {

int launch(const std::string& file, const std::vector<std::string>& sets,
           const std::string& record = "");
// Adds a recorder::McapRecorder of every topic, writing the bag `out`, to the bringup's
// container `container` (`launch --record` names the first): in process, it keeps up with a
// lockstep graph at full speed.
void add_recorder(graph::Bringup& bringup, const std::string& out, const std::string& container);
int node_list(double wait_s);
int topic_list(double wait_s, bool types);
int topic_echo(const std::string& topic, int count, double timeout_s, bool full);
int topic_hz(const std::string& topic, double duration_s, double timeout_s);
// list NODE | get NODE NAME | describe NODE NAME | set NODE NAME VALUE (ros2 param's output).
int param(const std::string& verb, const std::string& node, const std::vector<std::string>& rest,
          double timeout_s);
int bag_record(const std::string& out, const std::vector<std::string>& topics,
               const std::string& regex, const std::string& compression, double duration_s,
               int64_t chunk_size);
int bag_info(const std::string& bag);
int bag_reindex(const std::string& bag);
int bag_echo(const std::string& bag, const std::vector<std::string>& only, bool json, bool full);
int bag_play(const std::string& bag, double rate, bool loop, const std::vector<std::string>& only,
             double delay_s, bool clock);

// security.cpp: DDS Security keystores (iahrl/graph/security.hpp).
int security_create_keystore(const std::string& dir);
int security_create_enclave(const std::string& dir, const std::string& enclave);
int security_list_enclaves(const std::string& dir);
int security_create_permission(const std::string& dir, const std::string& enclave,
                               const std::string& policy);
int security_generate_policy(const graph::Bringup& bringup);

// shm.cpp: Fast DDS's files in /dev/shm (iahrl/graph/shm_files.hpp).
int shm_list(bool leftover_only);
int shm_clean(double min_age_s);

}  // namespace iahrl::cli
