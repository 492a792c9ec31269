# The plotting script's pure helpers (envelope, opening window, canopy axis angles), with
# Debian's interpreter: the one python3-matplotlib is installed for.
add_test(NAME plot_run_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_run_test.py
                 ${PROJECT_SOURCE_DIR}/scripts)
add_test(NAME plot_campaign_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/plot_campaign_test.py
                 ${PROJECT_SOURCE_DIR}/scripts)
