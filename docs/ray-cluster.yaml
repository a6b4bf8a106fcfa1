# An example configuration for Ray's cluster launcher: `ray up docs/ray-cluster.yaml` starts the
# machines, installs baxter2048 on each and joins them into one Ray cluster; then
#   ray attach docs/ray-cluster.yaml
#   baxter2048 evaluate --robot --agent dqn --games 10000 --workers 64 --backend ray --address auto \
#     --records runs/robot.jsonl --json runs/robot.json
# and `ray down docs/ray-cluster.yaml` stops them. It is documented here, not run by the project's tests:
# adapt the provider, region, image and instance types to your cloud account (Ray's docs list the
# fields: "Cluster YAML Configuration Options").
#
# The sizes: one head of 16 vCPUs and up to 3 workers of 16, 64 CPUs in all (benchmarks/RESULTS.md
# estimates a 10,000-game robot column on that many cores). Each node runs Debian 12 (what
# scripts/install-system-deps.sh expects) and builds the project as `make build EXTRAS=ray` does.

cluster_name: baxter2048

max_workers: 3            # worker nodes, the head aside
upscaling_speed: 1.0
idle_timeout_minutes: 10  # a worker idle this long is stopped

provider:
  type: aws
  region: eu-west-1
  cache_stopped_nodes: false   # stopped, not kept: a cluster that is down costs nothing

auth:
  ssh_user: admin              # Debian's AMIs

available_node_types:
  head:
    resources: {"CPU": 16}
    node_config:
      InstanceType: c6i.4xlarge  # 16 vCPUs, 32 GiB: a robot game's worker holds about 0.5 GB
      ImageId: ami-REPLACE-WITH-A-DEBIAN-12-AMI
      BlockDeviceMappings:
        - DeviceName: /dev/xvda
          Ebs: {VolumeSize: 40}
  worker:
    min_workers: 0
    max_workers: 3
    resources: {"CPU": 16}
    node_config:
      InstanceType: c6i.4xlarge
      ImageId: ami-REPLACE-WITH-A-DEBIAN-12-AMI
      InstanceMarketOptions: {MarketType: spot}  # a lost spot node loses no game: its games are played again

head_node_type: head

# The same project on every node: its Debian packages, its venv and the ray extra, the C++ core built.
file_mounts: {}
setup_commands:
  - sudo apt-get update -qq && sudo apt-get install -y -qq git make ca-certificates
  - test -d baxter2048 || git clone https://github.com/REPLACE-WITH-YOUR-FORK/baxter2048.git
  - cd baxter2048 && make build EXTRAS=ray
  - echo 'export PATH=$HOME/baxter2048/.venv/bin:$PATH RAY_USAGE_STATS_ENABLED=0' >> ~/.bashrc

# No dashboard, no usage stats; every worker takes one CPU, so --workers is the CPUs used.
head_start_ray_commands:
  - ray stop
  - RAY_USAGE_STATS_ENABLED=0 ray start --head --port=6379 --include-dashboard=false
    --autoscaling-config=~/ray_bootstrap_config.yaml --disable-usage-stats
worker_start_ray_commands:
  - ray stop
  - RAY_USAGE_STATS_ENABLED=0 ray start --address=$RAY_HEAD_IP:6379 --disable-usage-stats
