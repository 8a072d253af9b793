R"SQL(
-- Schema v2: acceleration components on samples (CSV import), run provenance,
-- one device per fit, and what an export wrote.

-- Gravity components along the device axes, g. NULL for station runs, where
-- they follow from position_deg (a_i = cos theta, a_p = sin theta, a_o = 0,
-- DOMAIN.md); set by `ats import` from the CSV columns.
ALTER TABLE samples ADD COLUMN input_g REAL;
ALTER TABLE samples ADD COLUMN pendulous_g REAL;
ALTER TABLE samples ADD COLUMN output_axis_g REAL;

-- Where a run came from: measured here ('station') or brought in by
-- `ats import` ('import', source_file = the CSV file as given).
ALTER TABLE runs ADD COLUMN source TEXT NOT NULL DEFAULT 'station'
  CHECK (source IN ('station', 'import'));
ALTER TABLE runs ADD COLUMN source_file TEXT;

-- The device a fit describes (ATS stores one fit per device); NULL only for
-- fits written by schema v1.
ALTER TABLE fits ADD COLUMN device_id INTEGER REFERENCES devices(id);
CREATE INDEX ix_fits_device ON fits(device_id, id);

-- What an export produced: the blob's CRC-32 (as stored in the blob) and the
-- file it was written to ('' when written to stdout).
ALTER TABLE coefficient_sets ADD COLUMN crc32 INTEGER;
ALTER TABLE coefficient_sets ADD COLUMN output_path TEXT NOT NULL DEFAULT '';
)SQL"
