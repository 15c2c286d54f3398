#include "io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/error.hpp"

namespace rb::io {

namespace fs = std::filesystem;

std::string temp_path_for(const std::string& final_path) {
  const fs::path p(final_path);
  std::string name(".");
  name.append(p.filename().string()).append(".tmp.").append(std::to_string(::getpid()));
  return (p.parent_path() / name).string();
}

static void fsync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw Error("cannot open " + path + " to flush it: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw Error("cannot flush " + path + ": " + std::strerror(errno));
}

namespace {
std::atomic<int> g_commit_countdown{0};
}

void inject_commit_failure(int n) { g_commit_countdown = n; }

void commit_file(const std::string& temp_path, const std::string& final_path) {
  fsync_path(temp_path);
  if (g_commit_countdown > 0 && --g_commit_countdown == 0)
    throw Error("injected fault: crash before renaming " + temp_path + " to " + final_path);
  if (std::rename(temp_path.c_str(), final_path.c_str()) != 0)
    throw Error("cannot rename " + temp_path + " to " + final_path + ": " + std::strerror(errno));
}

void write_file_atomic(const std::string& final_path, const std::string& content) {
  const std::string tmp = temp_path_for(final_path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error("cannot create " + tmp + ": " + std::strerror(errno));
  const std::size_t n = std::fwrite(content.data(), 1, content.size(), f);
  const bool ok = n == content.size() && std::fflush(f) == 0;
  std::fclose(f);
  if (!ok) {
    std::remove(tmp.c_str());
    throw Error("cannot write " + tmp + " (disk full?)");
  }
  commit_file(tmp, final_path);
}

void make_dirs(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create the folder " + dir + ": " + ec.message());
}

}  // namespace rb::io
