#pragma once
// Helpers for the reader/writer tests: small generated volumes, files written byte by byte, and a
// check that an input error names the file and the problem.
#include "common/error.h"
#include "common/volume.h"

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace keylight::test {

inline void writeText(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    REQUIRE(out.good());
}

inline void writeBytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes,
                       const std::string& prefix = "") {
    std::ofstream out(path, std::ios::binary);
    out << prefix;
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    REQUIRE(out.good());
}

inline std::vector<std::uint8_t> readAll(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

template <typename T> void store(std::vector<std::uint8_t>& bytes, std::size_t i, T v) {
    std::memcpy(bytes.data() + i * sizeof(T), &v, sizeof(T));
}

/// A volume whose every voxel differs from its neighbours and whose values use the type's range
/// (negative for the signed types, fractions for float, beyond float's range for float64), so a
/// swapped axis or byte shows.
inline RawVolume makeTestVolume(VoxelType type, glm::ivec3 dims = {5, 4, 3},
                                glm::dvec3 spacing = {0.5, 1.9532, 2.5}) {
    RawVolume v;
    v.dims = dims;
    v.spacing = spacing;
    v.type = type;
    const std::size_t n = v.voxelCount();
    v.bytes.resize(n * voxelSize(type));
    for (std::size_t i = 0; i < n; ++i) {
        switch (type) {
        case VoxelType::UInt8:
            v.bytes[i] = std::uint8_t((i * 37 + 11) % 256);
            break;
        case VoxelType::UInt16:
            store<std::uint16_t>(v.bytes, i, std::uint16_t(i * 2731 + 258));
            break;
        case VoxelType::Int16:
            store<std::int16_t>(v.bytes, i, std::int16_t(int(i) * 523 - 15000));
            break;
        case VoxelType::Float32:
            store<float>(v.bytes, i, float(i) * 0.37f - 3.1f);
            break;
        case VoxelType::Int8:
            store<std::int8_t>(v.bytes, i, std::int8_t(int(i * 37 % 256) - 128));
            break;
        case VoxelType::Int32:
            store<std::int32_t>(v.bytes, i, std::int32_t(int(i) * 19088743 - 2000000000));
            break;
        case VoxelType::UInt32:
            store<std::uint32_t>(v.bytes, i, std::uint32_t(i * 75913 + 4000000000u));
            break;
        case VoxelType::Float64:
            store<double>(v.bytes, i, double(i) * 1.0000000001e-3 - 1e200 * double(i % 2));
            break;
        }
    }
    return v;
}

/// Captures std::cerr (the readers' warnings) while it lives.
struct CerrCapture {
    std::ostringstream text;
    std::streambuf* old = std::cerr.rdbuf(text.rdbuf());
    ~CerrCapture() { std::cerr.rdbuf(old); }
};

/// Runs f and requires an InputError whose message contains every word (the file name among
/// them), printing the message either way.
template <typename F> void requireInputError(F&& f, std::initializer_list<std::string> words) {
    std::string message;
    bool thrown = false;
    try {
        f();
    } catch (const InputError& e) {
        thrown = true;
        message = e.what();
    }
    INFO("message: " << message);
    REQUIRE(thrown);
    for (const auto& w : words) {
        INFO("expected word: " << w);
        CHECK(message.find(w) != std::string::npos);
    }
}

} // namespace keylight::test
