"""The blocks: the FMU slave scripts, their physics (wecphys), the chain, body, device and mooring files and the C
models. Installed as orchestrator.blocks (the physics as orchestrator.blocks.wecphys); inside an FMU each slave
script and its modules (wecphys among them) are top-level modules of the FMU's resources."""
