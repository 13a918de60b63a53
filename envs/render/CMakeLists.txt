# mimic.envs.render: cairo drawings of env states; video through the ffmpeg binary (no codec code here).
pkg_check_modules(MIMIC_CAIRO REQUIRED IMPORTED_TARGET cairo)
mimic_module(NAME mimic.envs.render
  INTERFACES render.cppm render-draw.cppm render-sink.cppm
  SOURCES render-draw.cpp render-sink.cpp
  DEPS mimic.core mimic.envs.api mimic.envs.registry
  PRIVATE_LIBS PkgConfig::MIMIC_CAIRO)
