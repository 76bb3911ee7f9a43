# The run config every pse pod reads (/etc/pse/run/run.pbtxt): a copy of
# configs/formation_change.pbtxt (the deploy test keeps the two identical).
# For another experiment: kubectl -n pse create configmap pse-config \
#   --from-file=run.pbtxt=configs/navigation.pbtxt -o yaml --dry-run=client | kubectl apply -f -
# then restart the pods: kubectl -n pse rollout restart deployment; kubectl -n pse rollout restart statefulset.
apiVersion: v1
kind: ConfigMap
metadata:
  name: pse-config
  namespace: pse
  labels:
    app.kubernetes.io/part-of: pse
data:
  run.pbtxt: |
    # Formation change (the paper's headline task): 8 e-puck robots in a square
    # formation swap to the antipodal points among C4-symmetric obstacles.
    # Defaults of every field not written here: proto/config.proto.
    # Check with: pse config check configs/formation_change.pbtxt
    run_id: "formation-change"
    task: FORMATION_CHANGE
    level: 2.0            # Perlin heightfield amplitude grows with level; 0 = flat.
    algorithm: MAPPO
    variant: PSE
    seed: 1
    # The warm start's 40k imitated steps and nothing more: PPO after the warm
    # start drifts away from the roundabout, and even its first update can cost
    # the mode's success (docs/formation_change.md), so training stops where the
    # policy is one a robot could run. --steps for more.
    total_env_steps: 40000

    env {
      num_envs: 8         # Per actor process.
      formation_change {  # Departures from the supplement: docs/formation_change.md.
        robot_penalty: 0.35  # Per other robot closer than 5 cm (the risky gap), as near an obstacle.
        body_frame: true     # Offsets in the robot's own frame: the mode finishes (success 0 -> 0.82 +- 0.14).
        observe_centre: true # Where the robot is (motion capture knows): what driving the roundabout needs.
        team_reward: true    # Each robot the team's mean: cutting through the centre costs the cutter too.
        success_bonus: 20    # Team reward on the step every robot is at its goal.
      }
    }

    eval {
      every_iterations: 50  # The mode policy's success and risky-state rate in train.csv (eval_*).
      episodes: 10
    }

    symmetry {
      beta_augment: 0.001 # λ1 = D·exp(−0.001·k)
      beta_loss: 0.0005   # λ2 = D·exp(−0.0005·k)
      d_threshold: 0.85    # Below: regime C2, symmetry switched off.
      horizon: 1          # Paired rollouts of one step: paper Eq. 3 as written.
      # Rotations only: the roundabout is chiral, and a mirrored copy is the other
      # direction of travel (docs/formation_change.md, PSE past the warm start).
      group: C4
      per_element_lambda: true
      # Copies in place of samples, each ratio against the old policy at the copy:
      # the imitated roundabout is not symmetric, and a pull towards symmetry (Eq.
      # 5's anchor, or the consistency loss of joined copies) tears it apart
      # (docs/learning_experiments.md §13).
      augment: IN_PLACE
      copy_anchor: COPY
    }

    mappo {
      entropy_coef: 0.0   # Clamped wheel speeds: an entropy bonus only widened the Gaussian past them.
      action_std: 0.1     # Held: PPO explores near the imitated roundabout (a learned σ shrank until PPO broke).
      actor_lr: 1e-4      # Fine-tuning: at 7e-4 PPO left the roundabout within 50 iterations.
      critic_lr: 7e-4
      ppo_epochs: 10
      num_minibatches: 1
      chunk_length: 10
      rollout_steps: 50
      # Imitate the roundabout first (the last 70 % driven by the policy, DAgger:
      # at half, two seeds' robots stopped beside their goals on flat ground):
      # PPO alone drives the robots through each other (risky-state rate 0.47).
      warm_start { iterations: 100 epochs: 60 lr: 7e-4 learner_drives: 0.7 }
    }

    services {
      actors: 2
    }

    bus {
      dds_domain: 0
    }
