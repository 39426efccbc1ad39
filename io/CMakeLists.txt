# Where an output file goes: the one rule for every writer (symlinks followed, special files
# refused, exclusive temporaries next to the final file). The standard library and POSIX only,
# so that both render/ and tools/ link it without depending on each other.
add_library(efgsim_io STATIC output_path.cpp)
target_include_directories(efgsim_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(efgsim_io PRIVATE efgsim_warnings)
