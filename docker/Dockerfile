# coop-dds on Debian 12: the packages of scripts/setup.sh, a Release build, the programs on PATH.
# Build from the repository root: docker-compose -f docker/docker-compose.yml build
FROM debian:12
WORKDIR /opt/coop-dds
COPY . .
RUN bash scripts/setup.sh && bash scripts/build.sh && rm -rf /var/lib/apt/lists/*
ENV PATH=/opt/coop-dds/build/src/programs:$PATH
CMD ["coop", "--help"]
