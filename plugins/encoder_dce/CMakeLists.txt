# Needs LibTorch: built only when apnav_learning is.
if(TARGET apnav_learning)
  apnav_add_plugin(apnav_encoder_dce SOURCES dce_encoder_plugin.cpp LIBS apnav::learning)
endif()
