# What the programs run from scripts/: the study's figures (ffrig-study calls it from its data
# folder) and the lab launcher, installed as `ffrig-rig`.
ffrig_ship_data(${CMAKE_CURRENT_SOURCE_DIR}/study_plots.py ${CMAKE_CURRENT_SOURCE_DIR}/flexibility_plots.py
                ${CMAKE_CURRENT_SOURCE_DIR}/cff_plots.py ${CMAKE_CURRENT_SOURCE_DIR}/figure_labels.py)
install(FILES study_plots.py flexibility_plots.py cff_plots.py figure_labels.py DESTINATION ${FFRIG_INSTALL_DATADIR} COMPONENT runtime)
install(PROGRAMS rig DESTINATION ${CMAKE_INSTALL_BINDIR} RENAME ffrig-rig COMPONENT runtime)
# The launcher's modules (scripts/ffrig_rig/), beside the data: ffrig-rig finds them in
# PREFIX/share/ffrig/ffrig_rig.
install(DIRECTORY ffrig_rig DESTINATION ${FFRIG_INSTALL_DATADIR} COMPONENT runtime
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
# The JSON Schemas of index.json, controller.json and session.json (schemas/), which the
# launcher checks the files against: PREFIX/share/ffrig/schemas.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/schemas DESTINATION ${FFRIG_INSTALL_DATADIR} COMPONENT runtime
        FILES_MATCHING PATTERN "*.schema.json")
