saki_add_module(sim
  SOURCES demo_recording.cc image.cc mjcf.cc mujoco_backend.cc renderer.cc scripted_motion.cc
    simulated_camera.cc task_world.cc world.cc
  PUBLIC_DEPS saki::robot saki::scene
  PRIVATE_DEPS saki::skill saki::perception mujoco::mujoco PNG::PNG ${SAKI_EGL_LIBRARY})

saki_add_module_test(sim
  SOURCES test/world_test.cc test/backend_test.cc test/renderer_test.cc test/grasp_test.cc
    test/task_world_test.cc test/demo_recording_test.cc
  DEPS saki::sim saki::perception saki::skill saki::testing mujoco::mujoco)
