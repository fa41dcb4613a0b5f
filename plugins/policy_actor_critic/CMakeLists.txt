# Needs LibTorch: built only when apnav_learning is.
if(TARGET apnav_learning)
  apnav_add_plugin(apnav_policy_actor_critic SOURCES actor_critic_policy.cpp LIBS apnav::learning)
endif()
