// Whole files: read in one call, and written so that readers never see a write half done: the bytes
// go to a temporary file beside the target, which is then renamed over it (one rename on one file
// system is atomic). Used for checkpoints and policy files, metrics results and bag metadata. No
// DDS: libiahrl_files is a small static library the DDS-free cores link too.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace iahrl::graph {

// Writes `data` to `path` through `path` + ".tmp" and a rename. Throws std::runtime_error naming
// the file that could not be written or renamed; the previous content of `path` is then intact.
void write_file_atomic(const std::filesystem::path& path, std::string_view data);

// The whole content of `path`. Throws std::runtime_error "cannot read PATH" when it cannot be
// opened or read.
std::string read_file(const std::filesystem::path& path);

}  // namespace iahrl::graph
