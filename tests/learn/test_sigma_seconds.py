"""``handio learn --demo REC --sigma SECONDS``: the GMRF's sigma in seconds, as ``gist extract``'s."""

from gist.synth import generate
from handio.gloves import load_glove_layout
from handio.learning import recordings_gist
from handio.recording.glove_files import GloveRecording, save_glove_recording_csv


def _save(path, demo, layout, every=1):
    rec = GloveRecording(times=demo.times[::every], raw=demo.raw[::every], sensor_names=tuple(layout.sensors))
    save_glove_recording_csv(path, rec)
    return path


def test_sigma_in_seconds_is_the_frames_default_at_the_recordings_rate(tmp_path):
    layout = load_glove_layout("cyberglove_22")
    demos = generate("screw_cap")[:3]  # 20 fps: the default 5 frames are 0.25 s
    paths = [_save(tmp_path / f"d{k}.csv", d, layout) for k, d in enumerate(demos)]

    def motions(gist):
        return [(m.finger, m.label, m.start, m.end) for m in gist.sequence(include_idle=True)]

    default = recordings_gist(paths)
    assert motions(recordings_gist(paths, sigma_s=0.25)) == motions(default)
    assert motions(recordings_gist(paths, sigma_s=2.0)) != motions(default)  # the option is read
