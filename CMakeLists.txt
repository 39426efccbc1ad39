cmake_minimum_required(VERSION 3.20)
project(efgsim VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the physics tests and the studies are numerically heavy.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(EFGSIM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(EFGSIM_WERROR "Treat compiler warnings as errors" OFF)
option(EFGSIM_FUZZ "Build the libFuzzer target of the scene loader (clang, fuzz/)" OFF)
option(EFGSIM_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(EFGSIM_BUILD_TOOLS "Build the efgsim command and study tools" ${PROJECT_IS_TOP_LEVEL})
option(EFGSIM_PCH "Precompile the heavy headers of the tests and the efgsim command" ON)

# efgsim_precompile(TARGET HEADER...): the third-party and standard headers most files of TARGET
# include, parsed once per target instead of once per file (a clean build is what CI runs).
function(efgsim_precompile target)
  if(EFGSIM_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()

add_library(efgsim_warnings INTERFACE)
target_compile_options(efgsim_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                                 -Wno-sign-conversion)
# GCC 12 reports -Warray-bounds, -Wrestrict and -Wstringop-overflow/-overread inside libstdc++'s inlined std::string copies
# (char_traits::copy) for code as plain as vec.push_back(std::string("a") + b), depending on what
# else was inlined (precompiled headers change it): false positives in the standard library, not
# in efgsim; the sanitizer build (clang, ASan) checks bounds at run time.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(efgsim_warnings INTERFACE -Wno-array-bounds -Wno-restrict
                                                   -Wno-stringop-overflow -Wno-stringop-overread)
endif()
if(EFGSIM_WERROR)
  target_compile_options(efgsim_warnings INTERFACE -Werror)
endif()

if(EFGSIM_SANITIZE)
  # Line tables are all a sanitizer report's stack needs (file:line, inlined frames); full
  # debug information made the sanitizer build's compile about a fifth slower.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
                      $<IF:$<CXX_COMPILER_ID:Clang>,-gline-tables-only,-g1>)
  add_link_options(-fsanitize=address,undefined)
  # The runtime options (and LeakSanitizer's suppressions for third-party libraries) are
  # compiled into every program: tools/sanitizers/defaults.cpp.
  # An object library: from an archive the linker would never take them, since the runtime
  # already defines weak defaults.
  add_library(efgsim_sanitizer_defaults OBJECT tools/sanitizers/defaults.cpp)
  target_compile_definitions(efgsim_sanitizer_defaults PRIVATE
    EFGSIM_LSAN_SUPPRESSIONS="${PROJECT_SOURCE_DIR}/tools/sanitizers/lsan.supp")
  link_libraries(efgsim_sanitizer_defaults)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_subdirectory(engine)
# Where output files go (the standard library and POSIX only): linked by render/ and tools/.
add_subdirectory(io)

if(EFGSIM_BUILD_TOOLS OR EFGSIM_BUILD_TESTS OR EFGSIM_FUZZ)
  find_package(tomlplusplus REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_subdirectory(tools/scene)
endif()

if(EFGSIM_BUILD_TOOLS)
  find_package(CLI11 REQUIRED)
  find_package(fmt REQUIRED)
  add_subdirectory(render)
  add_subdirectory(tools)
endif()

if(EFGSIM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(EFGSIM_BUILD_TESTS OR EFGSIM_FUZZ)
  add_subdirectory(fuzz)
endif()
