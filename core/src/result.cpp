#include <camploc/core/result.h>

namespace camploc {

std::string_view toString(ErrorCode code) {
    switch (code) {
        case ErrorCode::kInvalidArgument: return "invalid-argument";
        case ErrorCode::kNotFound: return "not-found";
        case ErrorCode::kIo: return "io";
        case ErrorCode::kCorrupt: return "corrupt";
        case ErrorCode::kUnavailable: return "unavailable";
        case ErrorCode::kDeviceLost: return "device-lost";
        case ErrorCode::kTimeout: return "timeout";
        case ErrorCode::kBusy: return "busy";
        case ErrorCode::kUnsupported: return "unsupported";
        case ErrorCode::kInternal: return "internal";
    }
    return "unknown";
}

}  // namespace camploc
