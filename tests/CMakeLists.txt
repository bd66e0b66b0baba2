# Cross-service tests: multi-host (network namespaces), launcher + services end to end.
