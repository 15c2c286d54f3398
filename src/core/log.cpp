#include "core/log.hpp"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "core/error.hpp"

namespace rb {

void init_logging(int rank, const std::string& log_file, bool verbose, bool append) {
  std::vector<spdlog::sink_ptr> sinks;
  if (rank == 0) {
    auto console = std::make_shared<spdlog::sinks::stdout_sink_mt>();
    console->set_pattern("%v");
    console->set_level(verbose ? spdlog::level::debug : spdlog::level::info);
    sinks.push_back(console);
    if (!log_file.empty()) {
      try {
        auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_file, !append);
        file->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
        file->set_level(spdlog::level::debug);
        sinks.push_back(file);
      } catch (const spdlog::spdlog_ex& e) {
        throw Error("cannot open the log file " + log_file + ": " + e.what());
      }
    }
  } else {
    auto err = std::make_shared<spdlog::sinks::stderr_sink_mt>();
    err->set_pattern("[rank " + std::to_string(rank) + "] [%l] %v");
    err->set_level(spdlog::level::warn);
    sinks.push_back(err);
  }
  auto logger = std::make_shared<spdlog::logger>("riverblock", sinks.begin(), sinks.end());
  logger->set_level(spdlog::level::debug);
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

}  // namespace rb
