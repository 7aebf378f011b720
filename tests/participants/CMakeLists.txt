# The Python participants (python_structure.py, the FAKE fluid fake_fluid.py) and their codec
# fsip.py. They run with Debian's /usr/bin/python3 (python3-zmq, python3-numpy, python3-h5py);
# without those modules the tests are skipped with a message, not failed.
if(fsi_python_missing)
  message(STATUS "tests/participants: ${FSI_SYSTEM_PYTHON} lacks zmq/numpy/h5py; skipped")
  return()
endif()

set(dir ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME participants.fsip COMMAND ${FSI_SYSTEM_PYTHON} ${dir}/test_fsip.py)
foreach(check static python-vs-cpp mismatch kill concurrent hang silent nan unwritable full)
  add_test(NAME participants.${check}
           COMMAND ${FSI_SYSTEM_PYTHON} ${dir}/check_coupled.py
                   --bin $<TARGET_FILE_DIR:fsi-coupler>
                   --work ${CMAKE_CURRENT_BINARY_DIR}/${check} ${check})
endforeach()
set_tests_properties(participants.fsip participants.static participants.python-vs-cpp
                     participants.mismatch participants.kill participants.concurrent participants.hang
                     participants.silent participants.nan participants.unwritable participants.full PROPERTIES LABELS participants TIMEOUT 300)
set_tests_properties(participants.full PROPERTIES SKIP_RETURN_CODE 77)  # no mount(2): skipped, said so
