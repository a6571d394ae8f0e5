# coop::msg data model: IDL -> C++ at build time, with fastddsgen 2.3 (Fast DDS 2.9) or 4
# (Fast DDS 3), wrapped in the static library `coop_idl`.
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
# Files that declare only constants: fastddsgen 2.3 writes no PubSubTypes for them, 4 no
# PubSubTypes.cxx and no CdrAux.
set(COOP_IDL_CONSTANTS_ONLY bounds)

# The generator must match the library: fastddsgen 2.x writes type support for Fast DDS 2, 4.x
# for Fast DDS 3 (the generated headers refuse the other with #error).
execute_process(COMMAND ${FASTDDSGEN_EXECUTABLE} -version OUTPUT_VARIABLE gen_version_text
                ERROR_VARIABLE gen_version_error RESULT_VARIABLE gen_version_result)
string(REGEX MATCH "version ([0-9]+)\\.([0-9]+)\\.([0-9]+)" gen_version "${gen_version_text}")
set(COOP_FASTDDSGEN_VERSION "${CMAKE_MATCH_1}.${CMAKE_MATCH_2}.${CMAKE_MATCH_3}")
if(NOT gen_version)
  message(FATAL_ERROR "${FASTDDSGEN_EXECUTABLE} -version did not print a version "
                      "(${gen_version_text}${gen_version_error})")
endif()
if(NOT CMAKE_MATCH_1 EQUAL COOP_FASTDDS_GEN_MAJOR)
  message(FATAL_ERROR "${FASTDDSGEN_EXECUTABLE} is fastddsgen ${COOP_FASTDDSGEN_VERSION}, but "
                      "the library found is Fast DDS ${COOP_FASTDDS_VERSION}, whose type support "
                      "comes from fastddsgen ${COOP_FASTDDS_GEN_MAJOR}.x: install the generator "
                      "of the same Debian release (scripts/setup.sh) or set FASTDDSGEN_EXECUTABLE")
endif()
message(STATUS "coop-dds: fastddsgen ${COOP_FASTDDSGEN_VERSION}")

set(COOP_IDL_FILES)
foreach(name IN LISTS COOP_IDL_NAMES)
  list(APPEND COOP_IDL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl)
endforeach()

set(COOP_IDL_SOURCES)
set(COOP_IDL_REGISTER_DECLARATIONS "")
set(COOP_IDL_REGISTER_CALLS "")
foreach(name IN LISTS COOP_IDL_NAMES)
  if(COOP_FASTDDS_GEN_MAJOR EQUAL 2)
    # -typeobject adds <name>TypeObject.h/.cxx: the XTypes TypeObject of every type, put into
    # Fast DDS 2's process-wide TypeObjectFactory by register<name>Types(). Discovery then
    # announces each endpoint's type information, and the type lookup service can hand the
    # TypeObjects to tools that know no generated code (docs/dynamic_types.md). The
    # serialized samples are unchanged. The constructors' own registration calls are stripped
    # (strip_constructor_registration.cmake): one call per process registers them all.
    set(outputs ${COOP_IDL_GEN_DIR}/${name}.h ${COOP_IDL_GEN_DIR}/${name}.cxx
                ${COOP_IDL_GEN_DIR}/${name}TypeObject.h ${COOP_IDL_GEN_DIR}/${name}TypeObject.cxx)
    if(NOT name IN_LIST COOP_IDL_CONSTANTS_ONLY)
      list(APPEND outputs ${COOP_IDL_GEN_DIR}/${name}PubSubTypes.h
           ${COOP_IDL_GEN_DIR}/${name}PubSubTypes.cxx)
    endif()
    # fastddsgen 2.3 also writes the code of every file an input includes: each command writes
    # into a folder of its own and copies only its own files, so no command overwrites another's
    # stripped output, and parallel commands never write the same file.
    set(own_dir ${COOP_IDL_TMP_DIR}/${name})
    set(options -typeobject)
    set(output_dir ${own_dir})
    set(own_files)
    foreach(output IN LISTS outputs)
      get_filename_component(file ${output} NAME)
      list(APPEND own_files ${own_dir}/${file})
    endforeach()
    set(after COMMAND ${CMAKE_COMMAND} -E copy ${own_files} ${COOP_IDL_GEN_DIR}
        COMMAND ${CMAKE_COMMAND} -DFILE=${COOP_IDL_GEN_DIR}/${name}.cxx -DNAME=${name} -P
              ${CMAKE_CURRENT_SOURCE_DIR}/strip_constructor_registration.cmake)
    string(APPEND COOP_IDL_REGISTER_DECLARATIONS "void register${name}Types();\n")
    string(APPEND COOP_IDL_REGISTER_CALLS "    register${name}Types();\n")
  else()
    # fastddsgen 4: header-only types, the TypeObject support by default (registered by each
    # type's register_type, in Fast DDS 3's mutex-guarded registry). -no-dependencies: each
    # command writes only its own file's code (the includes have commands of their own);
    # -de final: the extensibility 2.3 gave every type (the XCDR1 bytes are the same).
    set(outputs ${COOP_IDL_GEN_DIR}/${name}.hpp ${COOP_IDL_GEN_DIR}/${name}PubSubTypes.hpp
                ${COOP_IDL_GEN_DIR}/${name}TypeObjectSupport.hpp
                ${COOP_IDL_GEN_DIR}/${name}TypeObjectSupport.cxx)
    if(NOT name IN_LIST COOP_IDL_CONSTANTS_ONLY)
      list(APPEND outputs ${COOP_IDL_GEN_DIR}/${name}PubSubTypes.cxx
           ${COOP_IDL_GEN_DIR}/${name}CdrAux.hpp ${COOP_IDL_GEN_DIR}/${name}CdrAux.ipp)
    endif()
    set(options -no-dependencies -de final)
    set(output_dir ${COOP_IDL_GEN_DIR})
    set(after)
    # The project includes coop/msg/<name>.h and <name>PubSubTypes.h with either generator.
    foreach(header ${name} ${name}PubSubTypes)
      file(WRITE ${COOP_IDL_GEN_DIR}/${header}.h.new
           "// Written by idl/CMakeLists.txt: fastddsgen 4 names its headers .hpp.\n"
           "#pragma once\n#include \"${header}.hpp\"\n")
      file(COPY_FILE ${COOP_IDL_GEN_DIR}/${header}.h.new ${COOP_IDL_GEN_DIR}/${header}.h
           ONLY_IF_DIFFERENT)
      file(REMOVE ${COOP_IDL_GEN_DIR}/${header}.h.new)
    endforeach()
  endif()
  add_custom_command(
    OUTPUT ${outputs}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${output_dir}
    COMMAND ${FASTDDSGEN_EXECUTABLE} -replace ${options} -d ${output_dir}
            -t ${COOP_IDL_TMP_DIR} -I ${CMAKE_CURRENT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/${name}.idl
    ${after}
    DEPENDS ${COOP_IDL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/strip_constructor_registration.cmake
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}
    COMMENT "fastddsgen ${name}.idl"
    VERBATIM)
  list(APPEND COOP_IDL_SOURCES ${outputs})
endforeach()

# One entry point for all files' type objects, called before the first participant: discovery
# reads them when an endpoint is created. With fastddsgen 4 it has nothing to do.
if(NOT COOP_FASTDDS_GEN_MAJOR EQUAL 2)
  set(COOP_IDL_REGISTER_CALLS
      "    // fastddsgen 4: each type's register_type puts its TypeObject in the registry.\n")
endif()
configure_file(type_objects.h.in ${COOP_IDL_GEN_DIR}/type_objects.h @ONLY)
configure_file(type_objects.cxx.in ${COOP_IDL_GEN_DIR}/type_objects.cxx @ONLY)
list(APPEND COOP_IDL_SOURCES ${COOP_IDL_GEN_DIR}/type_objects.h ${COOP_IDL_GEN_DIR}/type_objects.cxx)

add_library(coop_idl STATIC ${COOP_IDL_SOURCES})
# Generated code is not ours to fix: no coop_warnings here, and SYSTEM so that consumers
# building with -Werror are not failed by warnings inside generated headers.
target_include_directories(coop_idl SYSTEM PUBLIC ${COOP_IDL_GEN_ROOT})
target_link_libraries(coop_idl PUBLIC fastcdr ${COOP_FASTDDS})
target_compile_features(coop_idl PUBLIC cxx_std_17)
set_target_properties(coop_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
