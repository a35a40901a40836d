#pragma once
// bzip2 streams of test bytes, for the tests that write bzip2-encoded volume files (link
// BZip2::BZip2).
#include <bzlib.h>
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>

namespace keylight::test {

/// `in` compressed by bzip2 at block size 9.
inline std::vector<std::uint8_t> bzipped(const std::vector<std::uint8_t>& in) {
    std::vector<std::uint8_t> out(in.size() + in.size() / 100 + 700);
    unsigned size = unsigned(out.size());
    REQUIRE(BZ2_bzBuffToBuffCompress(reinterpret_cast<char*>(out.data()), &size,
                                     const_cast<char*>(reinterpret_cast<const char*>(in.data())),
                                     unsigned(in.size()), 9, 0, 0) == BZ_OK);
    out.resize(size);
    return out;
}

} // namespace keylight::test
