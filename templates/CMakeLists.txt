# templates/: template model, library, enumeration, instantiation, hand-built template checks.
hexdual_add_layer(templates)
if(TARGET hexdual_templates)
  target_link_libraries(hexdual_templates PUBLIC hexdual_dual hexdual_core)
  target_compile_definitions(hexdual_templates PRIVATE HEXDUAL_TEMPLATE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hexdual/templates)
endif()
