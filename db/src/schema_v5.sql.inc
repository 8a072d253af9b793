// schema_v5.sql.inc — migration 5: fit lineage — what a fit was made from, whether an
// export may take it, and the pin of a device's current fit (docs/schema.md "Fit lineage (v5)").
R"SQL(
-- request_key: the runs (id, status and sample count of the device when fitted), the
-- model and every fit option, and the software version, as canonical JSON: fitting the
-- same runs with the same options gives the same key, and `ats fit` returns the stored
-- fit instead of a duplicate. NULL for fits stored before v5 or by other programs.
ALTER TABLE fits ADD COLUMN request_key TEXT;
-- 1 when a run the fit used was neither completed nor imported when it was fitted
-- (`ats fit --allow-incomplete`): never the current fit by the rule, never exported
-- without `ats export --force`.
ALTER TABLE fits ADD COLUMN incomplete INTEGER NOT NULL DEFAULT 0 CHECK (incomplete IN (0, 1));
-- The calibrated range: result_json's temp_range_c, degC (NULL when it has none).
ALTER TABLE fits ADD COLUMN temp_min_c REAL;
ALTER TABLE fits ADD COLUMN temp_max_c REAL;
UPDATE fits SET temp_min_c = json_extract(result_json, '$.temp_range_c[0]'),
                temp_max_c = json_extract(result_json, '$.temp_range_c[1]')
WHERE json_valid(result_json);
-- Fits stored before v5: incomplete when a run they used is not completed or imported now.
UPDATE fits SET incomplete = 1
WHERE EXISTS (SELECT 1 FROM fit_runs fr JOIN runs r ON r.id = fr.run_id
              WHERE fr.fit_id = fits.id AND r.status <> 'completed' AND r.source <> 'import');
CREATE INDEX ix_fits_request ON fits(device_id, request_key);

-- A fit chosen by hand as its device's current fit (`ats fit --pin FIT`); at most one
-- per device. Removed by `ats fit --unpin --device SN`.
CREATE TABLE fit_pins (
  device_id INTEGER PRIMARY KEY REFERENCES devices(id),
  fit_id    INTEGER NOT NULL REFERENCES fits(id),
  pinned_at TEXT NOT NULL,
  pinned_by TEXT NOT NULL
);
)SQL"
