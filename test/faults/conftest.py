def pytest_configure(config):
    config.addinivalue_line("markers", "netns: needs root to build network namespaces (make test-faults only)")
    config.addinivalue_line("markers", "long: a soak of minutes (make test-faults only; make test stays within 12 minutes)")
