# SPDX-License-Identifier: Apache-2.0
shoal_unit_test(channel_test SOURCES channel_test.cpp LIBS shoal_channel)
