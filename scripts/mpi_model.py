#!/usr/bin/env python3
"""The speed-up model of docs/scale-out.md: time per generation / update on R
ranks x C cores from the counted traffic and the measured per-episode costs
(scripts/mpi_scaling.sh and the trainers' own summaries). Prints the table.

An allgather of V bytes in all costs ceil(log2 R) * alpha + (R - 1) / R * V / BW
(every rank receives the others' share; Open MPI's recursive doubling / ring)."""
import math

C = 32           # [-] cores per rank
BW = 1.25e9      # [B/s] 10 Gb/s per link
ALPHA = 50e-6    # [s] per message step over TCP
D = 137732       # [-] parameters of 13-[256,256,256]-2
RESULT = 407     # [B] one rollout result as sent (counted: 81,409 B for 200 results)
RECORD = 2400    # [B] one simulate episode record, no traces (counted: 11,968 B for 5)
STEP = 68        # [B] one trajectory step: 13 + 2 floats, one double
CHUNK = 2048     # [-] gradient_chunk columns


def allgather(r, volume):
    """Seconds to gather `volume` bytes (all ranks together) onto every rank."""
    return 0.0 if r == 1 else math.ceil(math.log2(r)) * ALPHA + (r - 1) / r * volume / BW


def es_generation(r, population, per_candidate, t_episode, t_candidate=0.030 / 40):
    """OpenAI-ES: the episodes on R x C cores; ask/tell on every rank (O(population d): measured
    30 ms for 40 candidates at d = 137,732); the results; the stop check."""
    episodes = population * per_candidate
    return (math.ceil(episodes / (r * C)) * t_episode + population * t_candidate
            + allgather(r, episodes * RESULT) + allgather(r, r))


def reinforce_update(r, batch, t_episode, steps=120, t_chunk=0.070, t_adam=0.002):
    """REINFORCE: the batch, its trajectories, the gradient chunks (each d floats), AdamW on every rank."""
    columns = batch * steps
    chunks = math.ceil(columns / CHUNK)
    return (math.ceil(batch / (r * C)) * t_episode + allgather(r, columns * STEP + batch * RESULT)
            + math.ceil(chunks / (r * C)) * t_chunk + allgather(r, chunks * 4 * D) + t_adam + allgather(r, r))


def simulate_run(r, episodes, t_episode=0.109):
    """simulate: the episodes, then their records."""
    return math.ceil(episodes / (r * C)) * t_episode + allgather(r, episodes * RECORD)


ROWS = [
    ("OpenAI-ES, 40 x 10 episodes, none stage (1.6 ms/episode)", lambda r: es_generation(r, 40, 10, 0.0016)),
    ("OpenAI-ES, 40 x 10 episodes, CEI stage (109 ms/episode)", lambda r: es_generation(r, 40, 10, 0.109)),
    ("OpenAI-ES, 1,000 x 10 episodes, none stage", lambda r: es_generation(r, 1000, 10, 0.0016)),
    ("OpenAI-ES, 1,000 x 10 episodes, CEI stage", lambda r: es_generation(r, 1000, 10, 0.109)),
    ("REINFORCE, batch 20 (default), CEI stage", lambda r: reinforce_update(r, 20, 0.109)),
    ("REINFORCE, batch 4,096, none stage (2 ms/episode)", lambda r: reinforce_update(r, 4096, 0.002)),
    ("REINFORCE, batch 4,096, CEI stage", lambda r: reinforce_update(r, 4096, 0.109)),
    ("simulate, 100,000 CEI episodes, --no-traces", lambda r: simulate_run(r, 100000)),
]

if __name__ == "__main__":
    print("| run (time per generation / update / run) | 1 x 32 | 8 x 32 | 64 x 32 | 512 x 32 |")
    print("|---|---|---|---|---|")
    for name, f in ROWS:
        t1 = f(1)
        cells = [f"{f(r) * 1000:.0f} ms ({t1 / f(r):.1f}x)" for r in (8, 64, 512)]
        print(f"| {name} | {t1 * 1000:.0f} ms | " + " | ".join(cells) + " |")
