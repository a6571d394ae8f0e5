# coop::msg data model: IDL -> C++ with fastddsgen 2.3 at build time, wrapped in the static
# library `coop_idl`.
#
# Generated files go to the build tree only, under gen/coop/msg, so consumers write
#   #include "coop/msg/agent.h"              // types
#   #include "coop/msg/agentPubSubTypes.h"   // TopicDataType implementations
#   #include "coop/msg/type_objects.h"       // coop::msg::registerTypeObjects()
# The generated files include each other by bare name ("header.h"); that resolves because they
# all sit in the same directory. Only gen/ is put on the include path, never gen/coop/msg, so
# names such as header.h cannot shadow anything else.

find_program(FASTDDSGEN_EXECUTABLE fastddsgen REQUIRED)

set(COOP_IDL_GEN_ROOT ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(COOP_IDL_GEN_DIR ${COOP_IDL_GEN_ROOT}/coop/msg)
# fastddsgen writes preprocessed temporaries to /tmp unless told otherwise (-t); keep them in
# the build tree so builds by different users do not collide.
set(COOP_IDL_TMP_DIR ${CMAKE_CURRENT_BINARY_DIR}/tmp)
file(MAKE_DIRECTORY ${COOP_IDL_GEN_DIR} ${COOP_IDL_TMP_DIR})

# Every IDL file in dependency order. Each command depends on all of them, because a change in
# an included file (geometry.idl) changes the generated code of its includers.
set(COOP_IDL_NAMES geometry header bounds agent object plant keyed)
# Files that declare only constants: fastddsgen 2.3 writes no PubSubTypes for them.
set(COOP_IDL_CONSTANTS_ONLY bounds)

# -typeobject adds <name>TypeObject.h/.cxx: the XTypes TypeObject of every type, put into
# Fast DDS's process-wide TypeObjectFactory by register<name>Types(). Discovery then announces
# each endpoint's type information, and the type lookup service can hand the TypeObjects to
# tools that know no generated code (docs/dynamic_types.md). The serialized samples are
# unchanged.
set(COOP_IDL_GEN_OPTIONS -typeobject)

set(COOP_IDL_FILES)
foreach(name IN LISTS COOP_IDL_NAMES)
  list(APPEND COOP_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
endforeach()

set(COOP_IDL_SOURCES)
foreach(name IN LISTS COOP_IDL_NAMES)
  set(outputs ${COOP_IDL_GEN_DIR}/${name}.h ${COOP_IDL_GEN_DIR}/${name}.cxx
              ${COOP_IDL_GEN_DIR}/${name}TypeObject.h ${COOP_IDL_GEN_DIR}/${name}TypeObject.cxx)
  if(NOT name IN_LIST COOP_IDL_CONSTANTS_ONLY)
    list(APPEND outputs ${COOP_IDL_GEN_DIR}/${name}PubSubTypes.h
         ${COOP_IDL_GEN_DIR}/${name}PubSubTypes.cxx)
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace ${COOP_IDL_GEN_OPTIONS} -d ${COOP_IDL_GEN_DIR}
            -t ${COOP_IDL_TMP_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl
    COMMAND ${CMAKE_COMMAND} -DFILE=${COOP_IDL_GEN_DIR}/${name}.cxx -DNAME=${name} -P
            ${CMAKE_CURRENT_SOURCE_DIR}/strip_constructor_registration.cmake
    DEPENDS ${COOP_IDL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/strip_constructor_registration.cmake
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND COOP_IDL_SOURCES ${outputs})
endforeach()

# One entry point for all files' type objects, called before the first topic: discovery reads the
# factory when an endpoint is created. (The generated constructors' own calls are stripped, see
# strip_constructor_registration.cmake.)
set(COOP_IDL_REGISTER_DECLARATIONS "")
set(COOP_IDL_REGISTER_CALLS "")
foreach(name IN LISTS COOP_IDL_NAMES)
  string(APPEND COOP_IDL_REGISTER_DECLARATIONS "void register${name}Types();\n")
  string(APPEND COOP_IDL_REGISTER_CALLS "    register${name}Types();\n")
endforeach()
configure_file(type_objects.h.in ${COOP_IDL_GEN_DIR}/type_objects.h @ONLY)
configure_file(type_objects.cxx.in ${COOP_IDL_GEN_DIR}/type_objects.cxx @ONLY)
list(APPEND COOP_IDL_SOURCES ${COOP_IDL_GEN_DIR}/type_objects.h ${COOP_IDL_GEN_DIR}/type_objects.cxx)

add_library(coop_idl STATIC ${COOP_IDL_SOURCES})
# Generated code is not ours to fix: no coop_warnings here, and SYSTEM so that consumers
# building with -Werror are not failed by warnings inside generated headers.
target_include_directories(coop_idl SYSTEM PUBLIC ${COOP_IDL_GEN_ROOT})
target_link_libraries(coop_idl PUBLIC fastcdr fastrtps)
target_compile_features(coop_idl PUBLIC cxx_std_17)
set_target_properties(coop_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
