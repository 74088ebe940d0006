// What the V4L2 and libcamera drivers share after a camera is lost (internal
// to hal/): the reopen backoff and the reopener thread (CameraReopener), and
// the frame source's side of it (ReopeningSource).
//
// A source hands its lost capture to lost(); from then on its next() calls
// step() instead of waiting for frames. step() never waits on the device: the
// lost capture is destroyed (which stops and closes it, slow on some drivers)
// and the open attempts run on the reopener thread; step() schedules the
// attempts on the injected clock (reopen_initial_ms, doubling after each
// failed attempt up to reopen_max_ms) and picks up their results. The
// messages and log lines are the same for every driver (docs/camera.md).
//
// Threading: start(), stop(), lost(), missing() and step() run on the
// source's caller thread; wake() may be called from any thread. The mutex is
// never held while the device is touched.
#pragma once

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include <camploc/core/log.h>
#include <camploc/core/result.h>
#include <camploc/hal/camera.h>
#include <camploc/hal/clock.h>

namespace camploc::hal::detail {

/// A configuration problem that retrying will not fix: a node that is not a
/// camera, a format or stream the camera does not offer.
inline bool isConfigurationError(const Error& e) {
    return e.code == ErrorCode::kUnsupported || e.code == ErrorCode::kInvalidArgument;
}

/// `Opened` is what a successful open returns (it owns the new capture);
/// `Capture` the driver's capture type, destroyed to close it.
template <class Opened, class Capture>
class CameraReopener {
public:
    using Open = std::function<Result<Opened>()>;
    using IsFinal = std::function<bool(const Error&)>;

    /// What step() found.
    struct Step {
        std::optional<Opened> opened;  ///< the camera is back: the source adopts it
        /// Otherwise kLost (backing off), kReopening (an attempt runs) or
        /// kFailed (an attempt failed for good).
        SourceState state = SourceState::kLost;
        std::string failure;  ///< the error of an attempt that just failed, for lastError
        Error error;          ///< for next(): kDeviceLost, or kUnavailable once kFailed
    };

    /// `source` names the camera in messages ("v4l2:/dev/video0"). `open`
    /// runs on the reopener thread and may block as long as the device takes.
    /// A failed attempt whose error `isFinal` accepts is not retried (empty:
    /// every failure is retried). The clock is borrowed.
    CameraReopener(std::string source, std::int64_t initialMs, std::int64_t maxMs, Clock& clock,
                   Open open, IsFinal isFinal = {})
        : source_(std::move(source)),
          initialMs_(initialMs),
          maxMs_(maxMs),
          clock_(clock),
          open_(std::move(open)),
          isFinal_(std::move(isFinal)),
          log_("camera") {}
    ~CameraReopener() { stop(); }
    CameraReopener(const CameraReopener&) = delete;
    CameraReopener& operator=(const CameraReopener&) = delete;

    const std::string& source() const { return source_; }

    /// Starts the reopener thread (idle until a loss).
    void start() {
        stop();
        thread_ = std::jthread([this](std::stop_token stop) { run(stop); });
    }

    /// Joins the reopener: at once when it is idle or backing off, after the
    /// running open or close returns otherwise (a call into the device cannot
    /// be interrupted). A capture it opened too late is closed.
    void stop() {
        if (thread_.joinable()) {
            thread_.request_stop();  // wakes its wait
            thread_.join();
        }
        std::vector<std::unique_ptr<Capture>> closing;
        std::optional<Result<Opened>> unused;
        {
            std::lock_guard lock(mutex_);
            closing.swap(toClose_);
            unused.swap(result_);
            attemptRequested_ = false;
        }
        inFlight_ = false;
    }

    /// The camera went away: `capture` is closed on the reopener thread and
    /// the first attempt is due after reopen_initial_ms. Returns next()'s
    /// kDeviceLost error.
    Error lost(std::unique_ptr<Capture> capture, const std::string& why) {
        {
            std::lock_guard lock(mutex_);
            toClose_.push_back(std::move(capture));
        }
        cv_.notify_one();
        restart();
        log_.warning("{}: camera lost ({}); reopening in {} ms", source_, why, delayMs_);
        return fail(ErrorCode::kDeviceLost, fmt::format("{}: camera lost: {}", source_, why));
    }

    /// The first open failed with an error worth retrying (the camera may
    /// appear later): scheduled as after a loss.
    void missing() { restart(); }

    /// The next step() starts an attempt without waiting out the backoff
    /// (a camera was hot-plugged). Any thread.
    void wake() { woken_.store(true); }

    /// One step while there is no capture; never waits on the reopener.
    /// `lastError` is the source's, for the messages.
    Step step(const std::string& lastError) {
        Step s;
        if (inFlight_) {
            std::optional<Result<Opened>> done;
            {
                std::lock_guard lock(mutex_);
                done.swap(result_);
            }
            if (!done) {
                s.state = SourceState::kReopening;
                s.error = fail(ErrorCode::kDeviceLost,
                               fmt::format("{}: camera lost ({}); reopen attempt {} in progress",
                                           source_, lastError, attempts_ + 1));
                return s;
            }
            inFlight_ = false;
            if (done->ok()) {
                log_.notice("{}: camera back after {} reopen attempt(s)", source_, attempts_ + 1);
                attempts_ = 0;
                s.opened.emplace(std::move(**done));
                s.state = SourceState::kStreaming;
                return s;
            }
            ++attempts_;
            s.failure = done->error().message;
            if (isFinal_ && isFinal_(done->error())) {
                log_.error("{}: reopen attempt {} failed ({}); not retried", source_, attempts_,
                           s.failure);
                s.state = SourceState::kFailed;
                s.error = fail(ErrorCode::kUnavailable,
                               fmt::format("{}: camera lost; reopen attempt {} failed ({}); not "
                                           "retried: a configuration problem",
                                           source_, attempts_, s.failure));
                return s;
            }
            delayMs_ = std::min(delayMs_ * 2, maxMs_);
            dueNs_ = clock_.nowNs() + delayMs_ * kNsPerMillisecond;
            s.error = fail(ErrorCode::kDeviceLost,
                           fmt::format("{}: camera lost; reopen attempt {} failed ({}); next in {} "
                                       "ms",
                                       source_, attempts_, s.failure, delayMs_));
            return s;
        }
        const MonotonicNs now = clock_.nowNs();
        if (now < dueNs_ && !woken_.load()) {
            s.error = fail(ErrorCode::kDeviceLost,
                           fmt::format("{}: camera lost ({}); next reopen in {} ms", source_,
                                       lastError, (dueNs_ - now) / kNsPerMillisecond));
            return s;
        }
        // A hot-plug notice that comes while this attempt runs is kept: the
        // camera may have appeared too late for it.
        woken_.store(false);
        {
            std::lock_guard lock(mutex_);
            attemptRequested_ = true;
        }
        cv_.notify_one();
        inFlight_ = true;
        s.state = SourceState::kReopening;
        s.error = fail(ErrorCode::kDeviceLost,
                       fmt::format("{}: camera lost ({}); reopen attempt {} started", source_,
                                   lastError, attempts_ + 1));
        return s;
    }

private:
    void restart() {
        attempts_ = 0;
        delayMs_ = initialMs_;
        dueNs_ = clock_.nowNs() + delayMs_ * kNsPerMillisecond;
        woken_.store(false);
    }

    /// Real time for the log lines (how long the caller's loop would have
    /// been blocked); the backoff itself is on the injected clock.
    static std::int64_t millisecondsSince(std::chrono::steady_clock::time_point start) {
        return std::chrono::duration_cast<std::chrono::milliseconds>(
                   std::chrono::steady_clock::now() - start)
            .count();
    }

    /// The reopener thread: closes lost captures, then runs the requested
    /// attempt and leaves its result for step().
    void run(const std::stop_token& stop) {
        std::unique_lock lock(mutex_);
        for (;;) {
            cv_.wait(lock, stop, [&] { return !toClose_.empty() || attemptRequested_; });
            if (!toClose_.empty()) {
                std::vector<std::unique_ptr<Capture>> closing;
                closing.swap(toClose_);
                lock.unlock();
                const auto closeStart = std::chrono::steady_clock::now();
                closing.clear();  // stops and closes the device: slow on some drivers
                log_.info("{}: lost device closed in {} ms (reopener thread)", source_,
                          millisecondsSince(closeStart));
                lock.lock();
                continue;
            }
            if (stop.stop_requested()) {
                return;
            }
            attemptRequested_ = false;
            lock.unlock();
            const auto openStart = std::chrono::steady_clock::now();
            std::optional<Result<Opened>> r(open_());
            const std::int64_t openMs = millisecondsSince(openStart);
            if (r->ok()) {
                log_.info("{}: reopened in {} ms (reopener thread)", source_, openMs);
            } else {
                log_.debug("{}: reopen attempt failed in {} ms (reopener thread): {}", source_,
                           openMs, r->error().message);
            }
            lock.lock();
            if (stop.stop_requested()) {
                lock.unlock();
                r.reset();  // a capture opened too late is closed here, not under the lock
                return;
            }
            result_ = std::move(r);
        }
    }

    const std::string source_;
    const std::int64_t initialMs_;
    const std::int64_t maxMs_;
    Clock& clock_;
    const Open open_;
    const IsFinal isFinal_;
    Logger log_;

    // The caller's thread only.
    std::int64_t delayMs_ = 0;
    MonotonicNs dueNs_ = 0;
    int attempts_ = 0;       ///< failed attempts since the loss
    bool inFlight_ = false;  ///< an attempt was requested and its result not yet taken

    std::atomic<bool> woken_{false};

    // Shared with the reopener thread, under mutex_.
    std::mutex mutex_;
    std::condition_variable_any cv_;
    std::vector<std::unique_ptr<Capture>> toClose_;  ///< lost captures to close
    bool attemptRequested_ = false;
    std::optional<Result<Opened>> result_;  ///< a finished attempt, for step()

    // Last: joined (stop()) before anything it uses is destroyed.
    std::jthread thread_;
};

/// The part of the V4L2 and libcamera frame sources that deals with losing
/// the camera: the capture, the status, and the reopener that brings the
/// capture back. A driver opens its capture in open() and takes it over in
/// adopt(); in start() it calls openFirst(), in next() (while there is no
/// capture) reopenStep(), on a loss captureLost(), and in stop()
/// stopCapture(). Its destructor must call stop(): the reopener calls open()
/// until it is joined.
///
/// Threading: as CameraReopener; status() from any thread. mutex_ guards
/// status_ and whatever the driver shares with its own threads; capture_
/// belongs to the caller's thread.
template <class Opened, class Capture>
class ReopeningSource : public FrameSource {
public:
    ReopeningSource(const ReopeningSource&) = delete;
    ReopeningSource& operator=(const ReopeningSource&) = delete;

    FrameSourceStatus status() const override {
        std::lock_guard lock(mutex_);
        return status_;
    }

protected:
    /// As CameraReopener's: `source` names the camera in messages, the
    /// backoff runs from `initialMs` doubling up to `maxMs` on `clock`, and
    /// a failed reopen attempt whose error `isFinal` accepts is not retried.
    ReopeningSource(std::string source, std::int64_t initialMs, std::int64_t maxMs, Clock& clock,
                    std::function<bool(const Error&)> isFinal = {})
        : reopener_(
              std::move(source), initialMs, maxMs, clock, [this] { return open(); },
              std::move(isFinal)) {}

    /// Opens the camera: from start() (openFirst) and on the reopener thread,
    /// never two at once. May block as long as the device takes.
    virtual Result<Opened> open() = 0;
    /// Takes over a capture open() made, on the caller's thread.
    virtual void adopt(Opened opened) = 0;

    const std::string& source() const { return reopener_.source(); }

    /// start()'s open: starts the reopener and opens the camera. A camera
    /// that is missing or fails to open is reported and then retried in the
    /// background with backoff, as after a loss (state kLost: a camera may
    /// appear after the daemon starts); a configuration problem
    /// (isConfigurationError) is final (kFailed).
    Status openFirst() {
        reopener_.start();
        Result<Opened> opened = open();
        if (!opened) {
            const Error& e = opened.error();
            const bool permanent = isConfigurationError(e);
            if (!permanent) {
                reopener_.missing();
            }
            std::lock_guard lock(mutex_);
            status_.lastError = e.message;
            status_.state = permanent ? SourceState::kFailed : SourceState::kLost;
            return e;
        }
        adopt(std::move(*opened));
        return {};
    }

    /// Whether next() without a capture should step the reopener (the
    /// camera is lost or being reopened), rather than report that the source
    /// is not streaming.
    bool reopening() const {
        std::lock_guard lock(mutex_);
        return status_.state == SourceState::kLost || status_.state == SourceState::kReopening;
    }

    /// One step of the reopen state machine (CameraReopener::step), never
    /// waiting on the reopener: ok once a capture is back (adopted), else
    /// next()'s error (kDeviceLost while there is no capture).
    Status reopenStep() {
        typename Reopener::Step s = reopener_.step(status().lastError);
        if (s.opened) {
            adopt(std::move(*s.opened));
            std::lock_guard lock(mutex_);
            ++status_.reopenCount;
            return {};
        }
        std::lock_guard lock(mutex_);
        status_.state = s.state;
        if (!s.failure.empty()) {
            status_.lastError = s.failure;
        }
        return s.error;
    }

    /// The camera went away: hands the capture to the reopener to close and
    /// schedules the first reopen attempt. Returns next()'s kDeviceLost.
    Error captureLost(const std::string& why) {
        {
            std::lock_guard lock(mutex_);
            status_.state = SourceState::kLost;
            status_.lastError = why;
        }
        return reopener_.lost(std::move(capture_), why);
    }

    /// The next reopen attempt starts without waiting out the backoff (a
    /// camera was hot-plugged). Any thread.
    void wakeReopener() { reopener_.wake(); }

    /// Joins the reopener (at once when it is idle or backing off, after a
    /// running open or close returns otherwise: a call into the device cannot
    /// be interrupted) and releases the capture.
    void stopCapture() {
        reopener_.stop();
        capture_.reset();
    }

    Logger log_{"camera"};
    // The caller's thread only.
    std::unique_ptr<Capture> capture_;
    // Read by status() from any thread, under mutex_.
    mutable std::mutex mutex_;
    FrameSourceStatus status_;

private:
    using Reopener = CameraReopener<Opened, Capture>;

    // Last: its thread is joined (by the driver's stop()) before anything it
    // uses is destroyed.
    Reopener reopener_;
};

}  // namespace camploc::hal::detail
