# templates/: template model, library, enumeration, instantiation, hand-built template checks.
hexdual_add_layer(templates)
if(TARGET hexdual_templates)
  # dual/ provides the conformity checker and sheet operations templates build on; the
  # layer still builds while dual has no sources (its target does not exist then).
  if(TARGET hexdual_dual)
    target_link_libraries(hexdual_templates PUBLIC hexdual_dual)
  endif()
  target_link_libraries(hexdual_templates PUBLIC hexdual_core)
  target_compile_definitions(hexdual_templates PRIVATE HEXDUAL_TEMPLATE_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hexdual/templates)
endif()
