#pragma once
// zlib or gzip streams of test bytes, for the tests that write compressed volume files.
#include <catch2/catch.hpp>
#include <cstdint>
#include <vector>
#include <zlib.h>

namespace keylight::test {

/// `in` deflated at level 6: a gzip stream (gzip) or a zlib stream.
inline std::vector<std::uint8_t> deflated(const std::vector<std::uint8_t>& in, bool gzip) {
    z_stream zs{};
    REQUIRE(deflateInit2(&zs, 6, Z_DEFLATED, gzip ? 16 + MAX_WBITS : MAX_WBITS, 8,
                         Z_DEFAULT_STRATEGY) == Z_OK);
    std::vector<std::uint8_t> out(deflateBound(&zs, uLong(in.size())) + 64);
    zs.next_in = const_cast<Bytef*>(in.data());
    zs.avail_in = uInt(in.size());
    zs.next_out = out.data();
    zs.avail_out = uInt(out.size());
    REQUIRE(deflate(&zs, Z_FINISH) == Z_STREAM_END);
    out.resize(zs.total_out);
    deflateEnd(&zs);
    return out;
}

} // namespace keylight::test
