# Optimistic window aborted: every agent restores its state at `to_tick` (from /swarm/rollback).
uint64 to_tick                      # step index to roll back to (state after step to_tick - 1)
uint64 epoch                        # the new epoch after the rollback
uint32 cause_uav_id                 # agent whose sync request caused the rollback
