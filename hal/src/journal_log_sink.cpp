#include <camploc/hal/journal_log_sink.h>

#include <fmt/format.h>
#include <sys/stat.h>
#include <sys/uio.h>
#include <unistd.h>
#include <systemd/sd-journal.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace camploc::hal {

namespace {

std::string journalKey(const std::string& key) {
    std::string out = "CAMPLOC_";
    for (char c : key) {
        const auto u = static_cast<unsigned char>(c);
        out += std::isalnum(u) ? static_cast<char>(std::toupper(u)) : '_';
    }
    return out;
}

}  // namespace

void JournalLogSink::write(const LogRecord& record) {
    std::vector<std::string> parts;
    parts.push_back(fmt::format("PRIORITY={}", static_cast<int>(record.level)));
    parts.push_back(fmt::format("MESSAGE={}: {}", record.category, record.message));
    parts.push_back(fmt::format("CAMPLOC_CATEGORY={}", record.category));
    parts.push_back("SYSLOG_IDENTIFIER=camplocd");
    if (record.fields != nullptr) {
        for (const LogField& f : *record.fields) {
            parts.push_back(journalKey(f.key) + "=" + f.value);
        }
    }
    std::vector<iovec> iov;
    iov.reserve(parts.size());
    for (std::string& p : parts) {
        iov.push_back(iovec{p.data(), p.size()});
    }
    if (sd_journal_sendv(iov.data(), static_cast<int>(iov.size())) < 0) {
        // The journal is gone (e.g. journald restarting): do not lose the line.
        StderrLogSink().write(record);
    }
}

bool stderrIsJournal() {
    const char* env = std::getenv("JOURNAL_STREAM");
    if (env == nullptr) {
        return false;
    }
    unsigned long long dev = 0;
    unsigned long long ino = 0;
    if (std::sscanf(env, "%llu:%llu", &dev, &ino) != 2) {
        return false;
    }
    struct stat st {};
    if (::fstat(STDERR_FILENO, &st) != 0) {
        return false;
    }
    return st.st_dev == dev && st.st_ino == ino;
}

std::shared_ptr<LogSink> makeDefaultLogSink() {
    if (stderrIsJournal()) {
        return std::make_shared<JournalLogSink>();
    }
    return std::make_shared<StderrLogSink>();
}

}  // namespace camploc::hal
