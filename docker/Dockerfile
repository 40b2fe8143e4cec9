# drone_racing on a bare Debian bookworm: the same install script and the same
# build the README commands and CI use.
#   docker build -f docker/Dockerfile -t drone_racing .
#   docker run --rm drone_racing                      # flies the default race
#   docker run --rm drone_racing ./scripts/test.sh    # runs every test
FROM debian:bookworm
ENV DEBIAN_FRONTEND=noninteractive
WORKDIR /drone_racing
COPY scripts/install_deps.sh scripts/install_deps.sh
RUN apt-get update -q && apt-get install -y -q --no-install-recommends ca-certificates \
    && bash scripts/install_deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN ./scripts/build.sh && ./scripts/build.sh tests
CMD ["./scripts/race.sh"]
