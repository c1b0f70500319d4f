# The documentation (mkdocs.yml, docs/): the site builds without a warning, its transcripts are
# what the programs print now, and its command lines run (docs/testing.md says how).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(FFRIG_MKDOCS mkdocs)
if(FFRIG_MKDOCS)
  # --strict: a broken link, a missing include (pymdownx.snippets' check_paths) fails the build.
  # Run from the top, where the snippets' paths start.
  add_test(NAME docs.site_builds
           COMMAND ${FFRIG_MKDOCS} build --strict --quiet -f ${PROJECT_SOURCE_DIR}/mkdocs.yml
                   -d ${CMAKE_BINARY_DIR}/site
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs.site_builds PROPERTIES LABELS "unit;docs" TIMEOUT 120)
else()
  message(WARNING "mkdocs not found (scripts/setup.sh installs it): docs.site_builds left out")
endif()
add_test(NAME docs.readme_shows_the_demo_transcript
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_transcripts.py --readme)
set_tests_properties(docs.readme_shows_the_demo_transcript PROPERTIES LABELS "unit;docs"
                     TIMEOUT 30 ENVIRONMENT "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
# Both run the rig's sessions (scripts/rig demo: network namespaces, root) and the study.
add_test(NAME docs.transcripts_match
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_transcripts.py)
set_tests_properties(docs.transcripts_match PROPERTIES LABELS "docs;lab;slow" TIMEOUT 1500
                     ENVIRONMENT "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}" RUN_SERIAL TRUE)
add_test(NAME docs.commands_run
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_doc_commands.py)
set_tests_properties(docs.commands_run PROPERTIES LABELS "docs;lab;slow" TIMEOUT 2400
                     ENVIRONMENT "FFRIG_SOURCE_DIR=${PROJECT_SOURCE_DIR}" RUN_SERIAL TRUE)
