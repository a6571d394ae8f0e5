# Middleware test suites.

include(GoogleTest)

# coop::msg data model: round trip through the generated PubSubTypes, boundedness (data-sharing
# precondition) and completeness of the test's own fill functions.
add_executable(test_idl_roundtrip test_idl_roundtrip.cpp)
target_link_libraries(test_idl_roundtrip PRIVATE coop_idl GTest::gtest_main coop_warnings)
# The generated type support's calls differ by version: through the compat header only.
target_include_directories(test_idl_roundtrip PRIVATE ${PROJECT_SOURCE_DIR}/include)
gtest_discover_tests(test_idl_roundtrip)

# Writer to reader in one process over each transport, and QoS behaviour.
function(coop_middleware_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE coop_middleware GTest::gtest_main coop_warnings)
  target_compile_definitions(${name} PRIVATE COOP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             COOP_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS middleware DISCOVERY_TIMEOUT 30)
endfunction()

coop_middleware_test(test_loopback test_loopback.cpp)
coop_middleware_test(test_reader_wait test_reader_wait.cpp)
# Shared-memory messages read to their end (Fast DDS 3.1.2's stale message ends).
coop_middleware_test(test_shm_messages test_shm_messages.cpp)
coop_middleware_test(test_qos_profiles test_qos_profiles.cpp)
coop_middleware_test(test_threads test_threads.cpp)
coop_middleware_test(test_qos_override test_qos_override.cpp)
# The type support refuses a sample Fast CDR cannot read (found by tests/fuzz).
coop_middleware_test(test_wire_type test_wire_type.cpp)
# DDS Security of the secure sets: intruders refused, no plaintext on the wire (makes its files
# with scripts/make_security.sh; the capture needs CAP_NET_RAW, else that test is skipped).
coop_middleware_test(test_security test_security.cpp)

# The topics through the dynamic-types API: dynamic_subscriber links Fast DDS only (never
# coop_idl, whose TypeObjects would otherwise be found in its own process) and learns each type
# from the publisher's participant; docs/dynamic_types.md. The dynamic-types API and the type
# lookup differ between the versions: Fast DDS 3 (generator 4) has its own source.
if(COOP_FASTDDS_GEN_MAJOR EQUAL 2)
  set(coop_dynamic_subscriber_source dynamic_subscriber.cpp)
else()
  set(coop_dynamic_subscriber_source dynamic_subscriber_v3.cpp)
endif()
add_executable(dynamic_subscriber ${coop_dynamic_subscriber_source})
target_link_libraries(dynamic_subscriber PRIVATE ${COOP_FASTDDS} fastcdr coop_warnings)
target_include_directories(dynamic_subscriber PRIVATE ${PROJECT_SOURCE_DIR}/include)
target_compile_features(dynamic_subscriber PRIVATE cxx_std_17)
coop_middleware_test(test_dynamic_types test_dynamic_types.cpp)
target_compile_definitions(test_dynamic_types
                           PRIVATE COOP_DYNAMIC_SUBSCRIBER="$<TARGET_FILE:dynamic_subscriber>")
add_dependencies(test_dynamic_types dynamic_subscriber)
