// schema_v4.sql.inc — migration 4: who runs a run (see docs/schema.md "Run
// sessions and leases (v4)"). Self-contained: one table, one index.
R"SQL(
-- One row per process (session) that ran a run: 1 = the process that started
-- it, 2 = its first resume, ... The row with ended_at NULL is the run's LEASE:
-- that process alone drives the run. It refreshes heartbeat_at every few
-- seconds; a lease whose process is gone is taken over by the next resume
-- (the old row gets ended_at and end_reason 'taken over: ...').
CREATE TABLE run_sessions (
  run_id           INTEGER NOT NULL REFERENCES runs(id),
  session          INTEGER NOT NULL,        -- 1, 2, ... per run
  pid              INTEGER NOT NULL,        -- process id on host
  host             TEXT    NOT NULL,        -- gethostname() of the process
  process_start    TEXT    NOT NULL DEFAULT '',  -- boot id + start tick (Linux): tells a reused pid apart
  started_at       TEXT    NOT NULL,        -- UTC ISO-8601
  heartbeat_at     TEXT    NOT NULL,        -- UTC ISO-8601, last sign of life
  heartbeat_time_s REAL,                    -- run time at that heartbeat, s
  ended_at         TEXT,                    -- UTC ISO-8601; NULL while the lease is held
  end_reason       TEXT,                    -- final run state, or 'taken over: ...'
  chamber_endpoint TEXT    NOT NULL DEFAULT '',  -- endpoint the session used (resume reuses it)
  clock            TEXT    NOT NULL DEFAULT '',  -- 'real', 'rig-stepped', 'rig-scaled x600'
  epoch_clock_s    REAL,                    -- the session's clock reading at run time 0, s
  epoch_unix_s     REAL,                    -- UTC (Unix seconds) at run time 0 (wall-clock sessions)
  first_time_s     REAL,                    -- run time at which the session started, s
  skipped_samples  INTEGER NOT NULL DEFAULT 0,  -- grid samples the interruption before it left out
  PRIMARY KEY (run_id, session)
) WITHOUT ROWID;

-- At most one holder per run.
CREATE UNIQUE INDEX ux_run_sessions_lease ON run_sessions(run_id) WHERE ended_at IS NULL;
)SQL"
