# The eval sweep of the embedded data as a Slurm job array on the local one-node cluster
# (tools/slurm/local-cluster.sh; .ci/run starts it; the test starts it itself when it is
# not running and stops what it started). Label `slurm`: `ctest -L slurm`.
if(TARGET probgrasp)
  add_test(NAME slurm.EvalArrayMergeAndResume
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/eval_array.sh $<TARGET_FILE:probgrasp>
                   ${PROJECT_BINARY_DIR}/test-tmp/slurm)
  set_tests_properties(slurm.EvalArrayMergeAndResume PROPERTIES
    LABELS slurm
    TIMEOUT 900
    RUN_SERIAL TRUE  # the cluster's two CPUs
    ENVIRONMENT "PROBGRASP_CACHE_DIR=${PROJECT_BINARY_DIR}/test-cache")
endif()
