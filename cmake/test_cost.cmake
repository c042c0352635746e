# racs_test_cost(NAME SECONDS [NAME SECONDS ...]): the COST of each test that
# this build tree has (tests that a configuration leaves out are skipped).
# A fresh build tree has no CTest timing data, so without a COST `ctest -j2`
# starts tests in their index order and a long one that starts last runs alone
# at the end; with its seconds at idle (AMD EPYC) CTest starts the long tests
# first. Once a tree has run, CTest's own measured costs take over.
function(racs_test_cost)
  set(args ${ARGN})
  while(args)
    list(POP_FRONT args name seconds)
    if(TEST ${name})
      set_tests_properties(${name} PROPERTIES COST ${seconds})
    endif()
  endwhile()
endfunction()
