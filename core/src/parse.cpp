#include <cerrno>
#include <cmath>
#include <cstdlib>

#include <camploc/core/parse.h>

namespace camploc {

// strtod and strtoll rather than std::from_chars: these are what the
// configuration, recording and manifest readers have always accepted
// (leading blanks, a leading '+', hexadecimal floating point).

std::optional<double> parseFiniteDouble(const std::string& text) {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || !std::isfinite(v)) {
        return std::nullopt;
    }
    return v;
}

std::optional<std::int64_t> parseInt64(const std::string& text) {
    errno = 0;
    char* end = nullptr;
    const long long v = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
        return std::nullopt;
    }
    return static_cast<std::int64_t>(v);
}

}  // namespace camploc
