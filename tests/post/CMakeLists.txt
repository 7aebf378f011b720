# `./fsi study` (post/study.py) on a short structure scene. Needs Debian's /usr/bin/python3 with
# numpy, h5py and matplotlib.
if(fsi_python_missing)
  return()
endif()
add_test(NAME post.study
         COMMAND ${FSI_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_study.py --work ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(post.study PROPERTIES LABELS post TIMEOUT 300)
