#include <atomic>
#include <cstdio>

#include <camploc/core/log.h>

namespace camploc {

namespace {

// The one piece of process-wide mutable state: where log records go.
std::atomic<std::shared_ptr<LogSink>>& sinkSlot() {
    static std::atomic<std::shared_ptr<LogSink>> slot{std::make_shared<StderrLogSink>()};
    return slot;
}

}  // namespace

std::string_view toString(LogLevel level) {
    switch (level) {
        case LogLevel::kDebug:
            return "debug";
        case LogLevel::kInfo:
            return "info";
        case LogLevel::kNotice:
            return "notice";
        case LogLevel::kWarning:
            return "warning";
        case LogLevel::kError:
            return "error";
    }
    return "unknown";
}

bool parseLogLevel(std::string_view text, LogLevel* level) {
    for (LogLevel l : {LogLevel::kDebug, LogLevel::kInfo, LogLevel::kNotice, LogLevel::kWarning,
                       LogLevel::kError}) {
        if (text == toString(l)) {
            *level = l;
            return true;
        }
    }
    return false;
}

void StderrLogSink::write(const LogRecord& record) {
    std::string line =
        fmt::format("{} {}: {}", toString(record.level), record.category, record.message);
    if (record.fields != nullptr) {
        for (const LogField& f : *record.fields) {
            line += fmt::format(" {}={}", f.key, f.value);
        }
    }
    line += '\n';
    // One fwrite per record keeps lines from different threads whole.
    std::fwrite(line.data(), 1, line.size(), stderr);
}

void MemoryLogSink::write(const LogRecord& record) {
    std::lock_guard lock(mutex_);
    entries_.push_back(Entry{record.level, std::string(record.category),
                             std::string(record.message),
                             record.fields ? *record.fields : std::vector<LogField>{}});
}

std::vector<MemoryLogSink::Entry> MemoryLogSink::entries() const {
    std::lock_guard lock(mutex_);
    return entries_;
}

std::shared_ptr<LogSink> setLogSink(std::shared_ptr<LogSink> sink) {
    if (!sink) {
        sink = std::make_shared<StderrLogSink>();
    }
    return sinkSlot().exchange(std::move(sink));
}

std::shared_ptr<LogSink> logSink() {
    return sinkSlot().load();
}

LogLevel LogConfig::levelFor(std::string_view category) const {
    auto it = categories.find(category);
    return it == categories.end() ? defaultLevel : it->second;
}

void Logger::emit(LogLevel level, const std::string& message,
                  const std::vector<LogField>* fields) const {
    LogRecord record{level, category_, message, fields};
    logSink()->write(record);
}

std::string RepeatLimiter::filter(const std::string& key, const std::string& message,
                                  std::int64_t nowNs, std::uint64_t count) {
    if (last_.empty()) {
        sinceNs_ = nowNs;
        total_ = 0;
    }
    total_ += count;
    if (key != last_) {
        last_ = key;
        lastLoggedNs_ = nowNs;
        suppressed_ = count - 1;
        return fmt::format("{}: {}", subject_, message);
    }
    suppressed_ += count;
    if (nowNs - lastLoggedNs_ < intervalNs_) {
        return {};
    }
    std::string out =
        fmt::format("{}: {} more {} in the last {:.0f} s (latest: {})", subject_, suppressed_,
                    noun_, static_cast<double>(nowNs - lastLoggedNs_) / 1e9, message);
    lastLoggedNs_ = nowNs;
    suppressed_ = 0;
    return out;
}

std::string RepeatLimiter::cleared(std::int64_t nowNs) {
    if (last_.empty()) {
        return {};
    }
    last_.clear();
    return fmt::format("{}: back after {:.0f} s, {} {}", subject_,
                       static_cast<double>(nowNs - sinceNs_) / 1e9, total_, noun_);
}

}  // namespace camploc
