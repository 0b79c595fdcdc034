# SPDX-License-Identifier: Apache-2.0
# Tests of idl/ and common/dds against real Cyclone DDS, in-process.
#
# DDS domain ids 150-199 belong to tests/dds: every test case uses its own id
# (listed at the top of dds_test.cpp), so ctest -j can run them at once, and
# other test folders must not use this range.
shoal_claim_domains(150 50 "tests/dds (the ids listed in dds_test.cpp)")
shoal_unit_test(dds_test SOURCES dds_test.cpp LIBS shoal_dds)
shoal_unit_test(rejects_test SOURCES rejects_test.cpp LIBS shoal_dds)
shoal_unit_test(status_adapters_test SOURCES status_adapters_test.cpp LIBS shoal_dds)
shoal_unit_test(raw_tap_test SOURCES raw_tap_test.cpp LIBS shoal_dds)

# The 10,000-sample memory test again under valgrind: any leak (definite,
# indirect or possible) or memory error fails. It runs on its own domain id
# (SHOAL_DDS_LEAK_DOMAIN) so it can run alongside the plain "[leak]" case.
find_program(VALGRIND_EXECUTABLE valgrind)
if(VALGRIND_EXECUTABLE)
  add_test(NAME dds_test_valgrind
    COMMAND ${VALGRIND_EXECUTABLE} --leak-check=full --error-exitcode=1
            --errors-for-leak-kinds=definite,indirect,possible
            $<TARGET_FILE:dds_test> "[leak]")
  set_tests_properties(dds_test_valgrind PROPERTIES
    ENVIRONMENT "SHOAL_DDS_LEAK_DOMAIN=199"
    LABELS "unit;valgrind"
    TIMEOUT 900)
endif()
