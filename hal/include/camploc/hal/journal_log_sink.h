// Logging to the systemd journal.
#pragma once

#include <memory>

#include <camploc/core/log.h>

namespace camploc::hal {

/// Sends each record to the journal with PRIORITY, MESSAGE, CAMPLOC_CATEGORY
/// and the record's fields as CAMPLOC_<KEY>.
class JournalLogSink final : public LogSink {
public:
    void write(const LogRecord& record) override;
};

/// True when stderr is connected to the journal, i.e. the JOURNAL_STREAM
/// variable that systemd sets names stderr's device and inode.
bool stderrIsJournal();

/// The journal sink when running under systemd with stderr on the journal,
/// the stderr sink otherwise.
std::shared_ptr<LogSink> makeDefaultLogSink();

}  // namespace camploc::hal
