// Prints keylight's transfer-function tables for every continuous preset of a ParaView file, as
// JSON, for tests/io/vtk_reference_test.py to compare with VTK's own evaluation:
//   tf_table_dump FILE ENTRIES [reference]  ->  {"NAME": [[r, g, b, a], ...], ...}
// With "reference", the reference renderer's own evaluation (reference/transfer_function.h)
// instead of common/'s table.
// A preset's window is its "keylight.TestWindow" [lo, hi] where present, else the range of its
// RGBPoints (the range ParaView's GetTable spans when it draws the colour bar).
#include "common/error.h"
#include "common/transfer_function.h"
#include "reference/transfer_function.h"

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

int main(int argc, char** argv) {
    using namespace keylight;
    const bool own = argc == 4 && std::string(argv[3]) == "reference";
    if (argc != 3 && !own) {
        std::fprintf(stderr, "usage: tf_table_dump FILE ENTRIES [reference]\n");
        return 2;
    }
    try {
        const std::filesystem::path file = argv[1];
        const int entries = std::stoi(argv[2]);
        std::ifstream in(file);
        const nlohmann::json doc = nlohmann::json::parse(in);
        std::printf("{");
        bool first = true;
        for (const auto& summary : listParaViewPresets(file)) {
            if (summary.categorical)
                continue;
            const TransferFunction tf = readParaViewTransferFunction(file, summary.name);
            glm::dvec2 window{tf.colors.front().x, tf.colors.back().x};
            for (const auto& p : doc)
                if (p.value("Name", "") == summary.name && p.contains("keylight.TestWindow"))
                    window = {p["keylight.TestWindow"][0].get<double>(),
                              p["keylight.TestWindow"][1].get<double>()};
            std::vector<glm::dvec4> table;
            if (own)
                table = reference::transferTable(tf, window, entries);
            else
                for (const glm::vec4& e : tf.table(entries, window))
                    table.emplace_back(e);
            std::printf("%s\n%s: [", first ? "" : ",", nlohmann::json(summary.name).dump().c_str());
            first = false;
            for (std::size_t i = 0; i < table.size(); ++i)
                std::printf("%s[%.17g,%.17g,%.17g,%.17g]", i ? "," : "", table[i].r, table[i].g,
                            table[i].b, table[i].a);
            std::printf("]");
        }
        std::printf("}\n");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "tf_table_dump: %s\n", e.what());
        return 1;
    }
    return 0;
}
