# fusion::mcap — MCAP files (https://mcap.dev, the log format of ROS 2 bags and Foxglove): a
# chunked, indexed writer (zstd, lz4 or none) and a reader that streams any MCAP (chunked or not,
# indexed or not) and reports what it cannot read by offset instead of failing. Needs Debian's
# libzstd-dev and liblz4-dev (linked by name, so an installed fusion needs nothing more).
find_path(FUSION_ZSTD_H zstd.h)
find_path(FUSION_LZ4F_H lz4frame.h)
find_library(FUSION_ZSTD_LIB zstd)
find_library(FUSION_LZ4_LIB lz4)
if(NOT FUSION_ZSTD_H OR NOT FUSION_LZ4F_H OR NOT FUSION_ZSTD_LIB OR NOT FUSION_LZ4_LIB)
  message(FATAL_ERROR "fusion::mcap needs zstd and lz4: apt-get install libzstd-dev liblz4-dev")
endif()
fusion_library(NAME mcap SOURCES src/records.cpp src/crc32.cpp src/codec.cpp src/writer.cpp
                                 src/reader.cpp src/summary.cpp PRIVATE_DEPS zstd lz4)
