# SPDX-License-Identifier: Apache-2.0
# Channel models: delay, jitter, update rate, Bernoulli and Gilbert-Elliott
# loss, acoustic propagation. Pure and seeded; used by the plant's world.
add_library(shoal_channel STATIC channel.cpp)
target_include_directories(shoal_channel PUBLIC ${PROJECT_SOURCE_DIR}/common)
shoal_target_defaults(shoal_channel)
