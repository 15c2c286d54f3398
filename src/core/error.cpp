#include "core/error.hpp"

#include <cstring>
#include <sstream>

namespace rb {

static std::string format_input_error(const std::string& file, int line, const std::string& key,
                                      const std::string& reason) {
  std::ostringstream s;
  s << (file.empty() ? std::string("<input>") : file);
  if (line > 0) s << ':' << line;
  s << ": ";
  if (!key.empty()) s << key << ": ";
  s << reason;
  return s.str();
}

InputError::InputError(const std::string& file, int line, const std::string& key, const std::string& reason)
    : Error(format_input_error(file, line, key, reason)), file_(file), key_(key), line_(line) {}

namespace detail {
void throw_check_failed(const char* cond, const char* file, int line, const std::string& msg) {
  const char* base = std::strrchr(file, '/');
  base = base ? base + 1 : file;
  std::ostringstream s;
  s << "check failed (" << cond << ") at " << base << ':' << line << ": " << msg;
  throw Error(s.str());
}
}  // namespace detail

}  // namespace rb
