# One machine with a GPU (profiles/README.md). With config/gpu.yaml merged over the config
# (train.device: cuda, train.group: all), every training runs in one job on the GPU (each
# type's networks as one batched ensemble) and the learned cells run their network's forward
# pass there; the simulations, numba on the CPU, take every other core:
#
#     snakemake --workflow-profile profiles/gpu all --configfile config/paper.yaml config/gpu.yaml
#
# torch must be a CUDA build: `pip install torch==2.13.0` from PyPI on Linux is one (our
# pinned CPU build is not); the training then refuses to start without a visible GPU.
cores: all
rerun-triggers: [mtime, params, input, software-env]
keep-going: true
rerun-incomplete: true
show-failed-logs: true
printshellcmds: true
latency-wait: 5
# One GPU: the group training holds it whole; the learned cells share it (their forward
# passes are small), at most 8 at a time.
resources:
  - gpu_slots=8
set-resources:
  ensemble:
    gpu_slots: 8
