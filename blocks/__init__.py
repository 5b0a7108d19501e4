"""The blocks: the FMU slave scripts, their physics (wecphys), the chain, body, device and mooring files and the C
models. Installed as orchestrator.blocks (its physics as orchestrator.physics); inside an FMU each slave script and
its modules are top-level modules of the FMU's resources."""
