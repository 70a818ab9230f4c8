// placeholder, replaced by the real tests
#include <catch2/catch.hpp>
TEST_CASE("watermark placeholder") { REQUIRE(true); }
