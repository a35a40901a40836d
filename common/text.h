#pragma once
// Small text helpers shared by the parsers and the command line.
#include <algorithm>
#include <cctype>
#include <string>

namespace keylight {

/// ASCII lower case (file extensions, keys, names); locale-independent for ASCII input.
inline std::string toLower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

} // namespace keylight
