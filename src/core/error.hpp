// riverblock — errors.
//
// Two kinds of failure, reported differently (STYLE.md "Errors"):
//  * rb::InputError — the user's input is wrong (case file, mesh file, command line).
//    One line naming file, key (and line) and reason; the program exits with code 2.
//  * rb::Error — anything else detected at run time: a failed always-on check (RB_CHECK),
//    a numerical blow-up, an I/O failure. Exit code 1 (blow-ups: 3).
// RB_CHECK is always on; RB_ASSERT only in debug builds. Both carry file:line.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace rb {

/// Run-time failure with a message that already names where it happened.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Bad user input: `file:line: key: reason`. Exit code 2.
class InputError : public Error {
 public:
  InputError(const std::string& file, int line, const std::string& key, const std::string& reason);
  InputError(const std::string& file, const std::string& key, const std::string& reason)
      : InputError(file, 0, key, reason) {}
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  int line() const { return line_; }

 private:
  std::string file_, key_;
  int line_ = 0;
};

/// A numerical blow-up (NaN/Inf, negative density, inverted element). Exit code 3.
class NumericalError : public Error {
 public:
  using Error::Error;
};

namespace detail {
[[noreturn]] void throw_check_failed(const char* cond, const char* file, int line, const std::string& msg);
}  // namespace detail

}  // namespace rb

/// Always-on check. Usage: RB_CHECK(n > 0, "n = " << n << " must be positive");
#define RB_CHECK(cond, msg_stream)                                                       \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::ostringstream rb_check_os_;                                                   \
      rb_check_os_ << msg_stream;                                                        \
      ::rb::detail::throw_check_failed(#cond, __FILE__, __LINE__, rb_check_os_.str());   \
    }                                                                                    \
  } while (0)

#ifndef NDEBUG
#define RB_ASSERT(cond, msg_stream) RB_CHECK(cond, msg_stream)
#else
#define RB_ASSERT(cond, msg_stream) \
  do {                              \
  } while (0)
#endif
