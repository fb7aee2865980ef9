"""The paper's experiment: the protocol (which episodes, with which seeds), the backends that
run them (serial, local processes, Ray), and the resumable results file."""
