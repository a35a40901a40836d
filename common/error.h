#pragma once
// The project's one error type: every failure a user can cause or see ends up here, with a message
// that names the file, flag or call and what was expected.
#include <stdexcept>
#include <string>

namespace keylight {

/// A failure with a user-facing message; the CLI prints it and exits non-zero.
class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

/// An input the user gave (file, flag, value) is malformed; message names it.
class InputError : public Error {
public:
    explicit InputError(const std::string& message) : Error(message) {}
};

} // namespace keylight

/// Always-on invariant check that prints both sides of the comparison.
#define KEYLIGHT_CHECK(cond, msg)                                                                  \
    do {                                                                                           \
        if (!(cond))                                                                               \
            throw ::keylight::Error(std::string("internal check failed: ") + #cond + ": " +        \
                                    (msg));                                                        \
    } while (0)
