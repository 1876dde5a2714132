// schema_test.cpp: the C++ validator against proto/examples (its twin,
// schema_check.py, holds proto/scene.schema.json to the same files).
#include "core/scene.h"
#include "io/image.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

using namespace pond;
namespace fs = std::filesystem;

TEST_CASE("every valid example passes the validator; every invalid one fails it") {
    fs::path root = POND_PROTO_DIR;
    int valid = 0, invalid = 0;
    for (const auto& entry : fs::directory_iterator(root / "examples" / "valid")) {
        INFO(entry.path());
        CHECK_NOTHROW(parse_scene(nlohmann::json::parse(read_file(entry.path().string()))));
        ++valid;
    }
    for (const auto& entry : fs::directory_iterator(root / "examples" / "invalid")) {
        INFO(entry.path());
        CHECK_THROWS_AS(parse_scene(nlohmann::json::parse(read_file(entry.path().string()))), scene_error);
        ++invalid;
    }
    CHECK(valid >= 5);
    CHECK(invalid >= 10);
}
