def pytest_configure(config):
    config.addinivalue_line("markers", "netns: needs root to build network namespaces (make test-faults only)")
