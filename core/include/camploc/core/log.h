// Logging: levelled, categorised, with structured fields.
//
// A Logger is a cheap value object owned by the component that logs; it holds
// its category and threshold. The only process-wide state is the sink that
// records go to (stderr by default; the daemon installs the journal sink from
// hal/ when it runs under systemd). Levels come from configuration (LogConfig).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fmt/format.h>

namespace camploc {

/// Severity, ordered; values follow syslog priorities where they exist.
enum class LogLevel { kDebug = 7, kInfo = 6, kNotice = 5, kWarning = 4, kError = 3 };

std::string_view toString(LogLevel level);
/// Parses "debug", "info", "notice", "warning", "error"; false if unknown.
bool parseLogLevel(std::string_view text, LogLevel* level);

/// A structured field (journal field name upper case, e.g. {"PLACE", "fuel"}).
struct LogField {
    std::string key;
    std::string value;
};

struct LogRecord {
    LogLevel level = LogLevel::kInfo;
    std::string_view category;
    std::string_view message;
    const std::vector<LogField>* fields = nullptr;  ///< may be null
};

/// Where records go. Implementations are thread-safe.
class LogSink {
public:
    virtual ~LogSink() = default;
    virtual void write(const LogRecord& record) = 0;
};

/// Writes "LEVEL category: message key=value ..." lines to stderr.
class StderrLogSink final : public LogSink {
public:
    void write(const LogRecord& record) override;
};

/// Keeps records in memory; for tests.
class MemoryLogSink final : public LogSink {
public:
    struct Entry {
        LogLevel level;
        std::string category;
        std::string message;
        std::vector<LogField> fields;
    };
    void write(const LogRecord& record) override;
    std::vector<Entry> entries() const;

private:
    mutable std::mutex mutex_;
    std::vector<Entry> entries_;
};

/// Installs the process-wide sink; returns the previous one. nullptr restores
/// the stderr sink.
std::shared_ptr<LogSink> setLogSink(std::shared_ptr<LogSink> sink);
std::shared_ptr<LogSink> logSink();

/// Log levels from configuration: a default and per-category overrides.
struct LogConfig {
    LogLevel defaultLevel = LogLevel::kInfo;
    std::map<std::string, LogLevel, std::less<>> categories;

    LogLevel levelFor(std::string_view category) const;
};

/// Keeps a condition that repeats every tick (a lost camera fails each read,
/// a full disk each log write) from flooding the log, and says when it ends.
/// A condition is named by a key (e.g. the error code), since its message
/// may change each time ("next reopen in 616 ms"):
/// - the first occurrence, and any other key, pass at once:
///   "camera: device-lost: next reopen in 700 ms";
/// - the same key again passes once per interval, with how many came
///   meanwhile and the latest message: "camera: 600 more frames failed in
///   the last 60 s (latest: next reopen in 90 ms)";
/// - cleared() after any occurrence gives the recovery line: "camera: back
///   after 63 s, 630 frames failed".
/// `subject` starts every line, `noun` counts the occurrences ("frames
/// failed", "lines lost"). Times are from any clock that only moves forward.
/// Not thread-safe (one per caller).
class RepeatLimiter {
public:
    RepeatLimiter(std::string subject, std::string noun, std::int64_t intervalNs)
        : subject_(std::move(subject)), noun_(std::move(noun)), intervalNs_(intervalNs) {}
    /// `count` occurrences at once (e.g. the log lines lost in one tick): the
    /// text to log now, or an empty string to stay silent.
    std::string filter(const std::string& key, const std::string& message, std::int64_t nowNs,
                       std::uint64_t count = 1);
    /// The condition ended: the recovery line when it had occurred since the
    /// last cleared(), else an empty string. Its next occurrence passes at once.
    std::string cleared(std::int64_t nowNs);
    /// True between an occurrence and cleared().
    bool active() const { return !last_.empty(); }

private:
    std::string subject_;
    std::string noun_;
    std::int64_t intervalNs_;
    std::string last_;  ///< the key of the current condition; empty: none
    std::int64_t sinceNs_ = 0;
    std::int64_t lastLoggedNs_ = 0;
    std::uint64_t suppressed_ = 0;
    std::uint64_t total_ = 0;
};

class Logger {
public:
    explicit Logger(std::string category, LogLevel threshold = LogLevel::kInfo)
        : category_(std::move(category)), threshold_(threshold) {}
    Logger(std::string category, const LogConfig& config)
        : category_(std::move(category)), threshold_(config.levelFor(category_)) {}

    const std::string& category() const { return category_; }
    LogLevel threshold() const { return threshold_; }
    bool enabled(LogLevel level) const {
        return static_cast<int>(level) <= static_cast<int>(threshold_);
    }

    template <typename... Args>
    void log(LogLevel level, fmt::format_string<Args...> format, Args&&... args) const {
        if (enabled(level)) {
            emit(level, fmt::format(format, std::forward<Args>(args)...), nullptr);
        }
    }
    /// Logs with structured fields (journal fields; key=value on stderr).
    template <typename... Args>
    void logFields(LogLevel level, const std::vector<LogField>& fields,
                   fmt::format_string<Args...> format, Args&&... args) const {
        if (enabled(level)) {
            emit(level, fmt::format(format, std::forward<Args>(args)...), &fields);
        }
    }
    template <typename... Args>
    void debug(fmt::format_string<Args...> f, Args&&... a) const {
        log(LogLevel::kDebug, f, std::forward<Args>(a)...);
    }
    template <typename... Args>
    void info(fmt::format_string<Args...> f, Args&&... a) const {
        log(LogLevel::kInfo, f, std::forward<Args>(a)...);
    }
    template <typename... Args>
    void notice(fmt::format_string<Args...> f, Args&&... a) const {
        log(LogLevel::kNotice, f, std::forward<Args>(a)...);
    }
    template <typename... Args>
    void warning(fmt::format_string<Args...> f, Args&&... a) const {
        log(LogLevel::kWarning, f, std::forward<Args>(a)...);
    }
    template <typename... Args>
    void error(fmt::format_string<Args...> f, Args&&... a) const {
        log(LogLevel::kError, f, std::forward<Args>(a)...);
    }

private:
    void emit(LogLevel level, const std::string& message,
              const std::vector<LogField>* fields) const;

    std::string category_;
    LogLevel threshold_;
};

}  // namespace camploc
