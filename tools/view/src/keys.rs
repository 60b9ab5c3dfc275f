//! The keys of `swarm view` and the [`Action`] each one asks for.
//! Not for: carrying the actions out (see `session`).

use ratatui::crossterm::event::{KeyCode, KeyEvent, KeyEventKind, KeyModifiers};

/// A user's wish, from a key.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    Quit,
    /// Live: freeze the display. Replay: play / pause.
    Pause,
    Zoom(f64),
    /// By a fraction of the visible width / height (right, up).
    Pan(f64, f64),
    Follow,
    Trails,
    Projection,
    Fit,
    /// Replay: seek by simulated seconds.
    Seek(f64),
    SeekStart,
    SeekEnd,
    Faster,
    Slower,
}

/// The action of a key, if any.
pub fn action_of(k: &KeyEvent) -> Option<Action> {
    if k.kind == KeyEventKind::Release {
        return None;
    }
    let ctrl = k.modifiers.contains(KeyModifiers::CONTROL);
    let shift = k.modifiers.contains(KeyModifiers::SHIFT);
    Some(match k.code {
        KeyCode::Char('c') | KeyCode::Char('d') if ctrl => Action::Quit,
        KeyCode::Char('q') | KeyCode::Char('Q') | KeyCode::Esc => Action::Quit,
        KeyCode::Char(' ') | KeyCode::Char('p') => Action::Pause,
        KeyCode::Char('+') | KeyCode::Char('=') => Action::Zoom(1.5),
        KeyCode::Char('-') | KeyCode::Char('_') => Action::Zoom(1.0 / 1.5),
        KeyCode::Char('h') => Action::Pan(-0.2, 0.0),
        KeyCode::Char('l') => Action::Pan(0.2, 0.0),
        KeyCode::Char('k') => Action::Pan(0.0, 0.2),
        KeyCode::Char('j') => Action::Pan(0.0, -0.2),
        KeyCode::Left if shift => Action::Pan(-0.2, 0.0),
        KeyCode::Right if shift => Action::Pan(0.2, 0.0),
        KeyCode::Up => Action::Pan(0.0, 0.2),
        KeyCode::Down => Action::Pan(0.0, -0.2),
        KeyCode::Left => Action::Seek(-5.0),
        KeyCode::Right => Action::Seek(5.0),
        KeyCode::PageUp => Action::Seek(-60.0),
        KeyCode::PageDown => Action::Seek(60.0),
        KeyCode::Home => Action::SeekStart,
        KeyCode::End => Action::SeekEnd,
        KeyCode::Char('c') | KeyCode::Char('f') => Action::Follow,
        KeyCode::Char('t') => Action::Trails,
        KeyCode::Char('v') => Action::Projection,
        KeyCode::Char('0') => Action::Fit,
        KeyCode::Char(']') => Action::Faster,
        KeyCode::Char('[') => Action::Slower,
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(code: KeyCode, m: KeyModifiers) -> KeyEvent {
        KeyEvent::new(code, m)
    }

    #[test]
    fn keys_map_to_actions() {
        let none = KeyModifiers::NONE;
        assert_eq!(
            action_of(&key(KeyCode::Char('q'), none)),
            Some(Action::Quit)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('c'), KeyModifiers::CONTROL)),
            Some(Action::Quit)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('c'), none)),
            Some(Action::Follow)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char(' '), none)),
            Some(Action::Pause)
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('+'), none)),
            Some(Action::Zoom(1.5))
        );
        assert_eq!(
            action_of(&key(KeyCode::Left, none)),
            Some(Action::Seek(-5.0))
        );
        assert_eq!(
            action_of(&key(KeyCode::Left, KeyModifiers::SHIFT)),
            Some(Action::Pan(-0.2, 0.0))
        );
        assert_eq!(
            action_of(&key(KeyCode::Char('v'), none)),
            Some(Action::Projection)
        );
        assert_eq!(action_of(&key(KeyCode::Char('z'), none)), None);
        let mut release = key(KeyCode::Char('q'), none);
        release.kind = KeyEventKind::Release;
        assert_eq!(action_of(&release), None);
    }
}
