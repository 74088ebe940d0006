// Result type of the real-time path: a value or an error code with a message.
//
// The real-time path (capture, localize, publish) never throws; functions on it
// return Result<T> (or Status when there is no value). Exceptions are for
// start-up and configuration only. GCC 12 has no std::expected (C++23) and
// Debian 12 packages no tl::expected, hence this small type.
#pragma once

#include <cassert>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace camploc {

enum class ErrorCode {
    kInvalidArgument,  ///< the caller passed something out of range or malformed
    kNotFound,         ///< a named file, device or entry does not exist
    kIo,               ///< an operating-system call failed
    kCorrupt,          ///< data failed validation (checksum, format, version)
    kUnavailable,      ///< nothing there yet (no frame, no fix); try again later
    kDeviceLost,       ///< the device went away (unplugged, link down)
    kTimeout,          ///< a deadline or time budget ran out
    kBusy,             ///< a queue or resource is full
    kUnsupported,      ///< a valid request this build or device cannot serve
    kInternal,         ///< a bug: an invariant did not hold
};

/// Short lower-case name of an error code, e.g. "device-lost".
std::string_view toString(ErrorCode code);

struct Error {
    ErrorCode code = ErrorCode::kInternal;
    std::string message;  ///< what failed, naming the file, device or field
};

/// Either a T or an Error. Access to the wrong alternative is a programming
/// error (checked by assert in debug builds).
template <typename T>
class [[nodiscard]] Result {
public:
    Result(T value) : data_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit
    Result(Error error) : data_(std::in_place_index<1>, std::move(error)) {}  // NOLINT: implicit

    bool ok() const { return data_.index() == 0; }
    explicit operator bool() const { return ok(); }

    const T& value() const& {
        assert(ok());
        return std::get<0>(data_);
    }
    T& value() & {
        assert(ok());
        return std::get<0>(data_);
    }
    T&& value() && {
        assert(ok());
        return std::get<0>(std::move(data_));
    }
    const T& operator*() const& { return value(); }
    T& operator*() & { return value(); }
    const T* operator->() const { return &value(); }
    T* operator->() { return &value(); }

    const Error& error() const {
        assert(!ok());
        return std::get<1>(data_);
    }

    T valueOr(T fallback) const& { return ok() ? value() : std::move(fallback); }

private:
    std::variant<T, Error> data_;
};

/// Success or an Error, for operations without a value.
class [[nodiscard]] Status {
public:
    Status() = default;
    Status(Error error) : error_(std::move(error)), ok_(false) {}  // NOLINT: implicit

    bool ok() const { return ok_; }
    explicit operator bool() const { return ok_; }
    const Error& error() const {
        assert(!ok_);
        return error_;
    }

private:
    Error error_;
    bool ok_ = true;
};

/// Builds an Error; reads well at a return statement: `return fail(kIo, ...)`.
inline Error fail(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

}  // namespace camploc
