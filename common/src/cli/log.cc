#include "skein/cli/log.h"

#include <memory>
#include <string>

#include <spdlog/sinks/stdout_color_sinks.h>

namespace skein::cli {

void InitLogging(std::string_view process, LogLevel level) {
  auto sink = std::make_shared<spdlog::sinks::stderr_color_sink_mt>(spdlog::color_mode::automatic);
  auto logger = std::make_shared<spdlog::logger>(std::string(process), std::move(sink));
  logger->set_pattern("%Y-%m-%d %H:%M:%S.%e [%n] %^%l%$: %v");
  logger->set_level(level);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(std::move(logger));
}

LogThrottle::LogThrottle(int burst, std::int64_t window_ns)
    : burst_(burst < 1 ? 1 : burst), window_ns_(window_ns) {}

bool LogThrottle::Allow(std::int64_t now_ns, std::uint64_t* suppressed) {
  if (!started_ || now_ns - window_start_ns_ >= window_ns_) {
    started_ = true;
    window_start_ns_ = now_ns;
    in_window_ = 0;
  }
  if (in_window_ >= burst_) {
    ++suppressed_;
    ++total_suppressed_;
    return false;
  }
  ++in_window_;
  *suppressed = suppressed_;
  suppressed_ = 0;
  return true;
}

}  // namespace skein::cli
