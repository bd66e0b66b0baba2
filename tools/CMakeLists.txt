# tools/: command-line programs (bin/hrc-*). Tools without DDS are always built;
# DDS-dependent tools are guarded with if(TARGET hrc::comm).
add_subdirectory(launch)
if(TARGET hrc::comm)
  add_subdirectory(topic)    # hrc-topic (docs/cli.md)
  add_subdirectory(service)  # hrc-service (docs/cli.md)
endif()
