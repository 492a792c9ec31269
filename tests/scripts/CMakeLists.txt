# The plotting script's pure helpers (envelope, opening window, canopy axis angles), with
# Debian's interpreter: the one python3-matplotlib is installed for.
add_test(NAME plot_run_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_run_test.py
                 ${PROJECT_SOURCE_DIR}/scripts)
add_test(NAME plot_campaign_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_campaign_test.py
                 ${PROJECT_SOURCE_DIR}/scripts)
# scripts/slurm-campaign.sh on a real one-node Slurm (slurmctld, slurmd and munged started in a
# temporary folder by the script): 4 shards and the merge against a single-process run. Skipped
# (exit 77, with the reason) where slurm-wlm and munge are not installed or cannot start.
add_test(NAME SlurmCampaignTest.FourShardsMergeIntoTheSingleProcessTables
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_campaign_test.sh $<TARGET_FILE:parasim>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(SlurmCampaignTest.FourShardsMergeIntoTheSingleProcessTables PROPERTIES
                     SKIP_RETURN_CODE 77 TIMEOUT 300)
# docker/campaign-job.yaml (a Kubernetes Indexed Job) and docker/campaign-merge-job.yaml: their
# containers' commands run here as the pods would run them, merged against a single-process run.
add_test(NAME KubernetesManifestTest.IndexedJobShardsMergeIntoTheSingleProcessTables
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/k8s_manifest_test.py
                 $<TARGET_FILE:parasim> ${PROJECT_SOURCE_DIR})
