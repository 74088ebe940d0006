// A text progress bar on stderr for long commands (redrawn in place on a
// terminal, one line per 10% otherwise).
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

#include <unistd.h>

namespace camploc::tools {

class ProgressBar {
public:
    ProgressBar() : tty_(isatty(fileno(stderr)) != 0) {}
    ~ProgressBar() { finish(); }
    ProgressBar(const ProgressBar&) = delete;
    ProgressBar& operator=(const ProgressBar&) = delete;

    void operator()(std::string_view stage, std::size_t done, std::size_t total) {
        if (stage != stage_) {
            finish();
            stage_ = std::string(stage);
            lastTenth_ = -1;
        }
        const int width = 30;
        const double f = total ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
        const int tenth = static_cast<int>(f * 10);
        if (!tty_ && tenth == lastTenth_ && done != total) {
            return;
        }
        lastTenth_ = tenth;
        const int filled = static_cast<int>(f * width);
        std::fprintf(stderr, "%s%-12s [%s%s] %3d%% %zu/%zu%s", tty_ ? "\r" : "", stage_.c_str(),
                     std::string(static_cast<std::size_t>(filled), '#').c_str(),
                     std::string(static_cast<std::size_t>(width - filled), ' ').c_str(),
                     static_cast<int>(f * 100), done, total, tty_ ? "" : "\n");
        open_ = tty_;
    }
    void finish() {
        if (open_) {
            std::fputc('\n', stderr);
            open_ = false;
        }
    }

private:
    bool tty_;
    bool open_ = false;
    std::string stage_;
    int lastTenth_ = -1;
};

}  // namespace camploc::tools
