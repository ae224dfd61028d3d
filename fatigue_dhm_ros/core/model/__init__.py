"""The operator: body, landmarks, contacts, strength, fatigue, population sampling."""
