# Middleware test suites.

include(GoogleTest)

# coop::msg data model: round trip through the generated PubSubTypes, boundedness (data-sharing
# precondition) and completeness of the test's own fill functions.
add_executable(test_idl_roundtrip test_idl_roundtrip.cpp)
target_link_libraries(test_idl_roundtrip PRIVATE coop_idl GTest::gtest_main coop_warnings)
gtest_discover_tests(test_idl_roundtrip)
