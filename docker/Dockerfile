# drone_racing on a bare Debian bookworm: the same install script, build and test command the
# README commands and CI use. FlightGoggles' AlphaPilot data is never part of the repository (nor of
# the image): mount it at run time. From the repository root:
#   docker build -f docker/Dockerfile -t drone_racing .
#   docker run --rm -v $PWD/../shared/alphapilot:/data:ro drone_racing                     # every test
#   docker run --rm -v $PWD/../shared/alphapilot:/data:ro drone_racing ./scripts/race.sh   # the default race
FROM debian:bookworm
ENV DEBIAN_FRONTEND=noninteractive DR_ALPHAPILOT_DATA=/data
WORKDIR /drone_racing
COPY scripts/install_deps.sh scripts/python_env.sh scripts/
COPY python/requirements.txt python/requirements.txt
RUN bash scripts/install_deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN bash scripts/build.sh && bash scripts/build.sh tests
CMD ["./scripts/test.sh"]
