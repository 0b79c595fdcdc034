# SPDX-License-Identifier: Apache-2.0
# MCAP recording and replay (mcap.dev/spec): a writer, a reader and the
# replay's pacing. Pure: no DDS. zstd compresses the chunks, zlib's crc32
# checks them.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(ZLIB REQUIRED)

add_library(shoal_mcap STATIC mcap_bytes.cpp mcap_writer.cpp mcap_reader.cpp player.cpp)
target_include_directories(shoal_mcap PUBLIC ${PROJECT_SOURCE_DIR}/common)
target_link_libraries(shoal_mcap PUBLIC fmt::fmt PRIVATE PkgConfig::ZSTD ZLIB::ZLIB)
shoal_target_defaults(shoal_mcap)
