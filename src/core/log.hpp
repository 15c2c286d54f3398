// riverblock — logging (spdlog). Rank 0 logs info and above to the console and to
// <out>/riverblock.log; other ranks log warnings and errors to stderr, prefixed by their rank.
#pragma once

#include <string>

namespace rb {

/// Set up the default logger. `log_file` empty: console only; `append`: continue the file (a
/// restarted run) instead of starting it afresh.
void init_logging(int rank, const std::string& log_file, bool verbose, bool append = false);

}  // namespace rb
