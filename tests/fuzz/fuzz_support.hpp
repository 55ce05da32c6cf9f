#pragma once
// Shared by the fuzz targets: the input as a file (the parsers under test read files), in a
// directory of this process's own that is removed at exit.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace iahrl::fuzz {

class Scratch {
 public:
  Scratch() {
    char tmpl[] = "/tmp/iahrl_fuzz_XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    dir_ = d ? d : "/tmp";
  }
  ~Scratch() {
    std::error_code ec;
    if (dir_ != "/tmp") std::filesystem::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  // Writes `size` bytes to `name` in the directory; returns its path.
  std::string write(const std::string& name, const uint8_t* data, std::size_t size) const {
    const std::string path = dir_ + "/" + name;
    if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
      if (size > 0) std::fwrite(data, 1, size, f);
      std::fclose(f);
    }
    return path;
  }
  std::string write(const std::string& name, const std::string& text) const {
    return write(name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
  }
  const std::string& dir() const noexcept { return dir_; }

 private:
  std::string dir_;
};

}  // namespace iahrl::fuzz
