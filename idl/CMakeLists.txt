# The DDS topics of DESIGN.md, compiled by idlc into one library.
idlc_generate(TARGET shoal_idl FILES ${CMAKE_CURRENT_SOURCE_DIR}/shoal.idl WARNINGS no-implicit-extensibility)
